// The replay's plan and its paced, reordered run (replayer.h).
#include "tentacle/replay/replayer.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include "tentacle/cdr/decoder.h"
#include "tentacle/cdr/idl.h"
#include "tentacle/msg/topic_catalog.h"

namespace tentacle::replay {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;

const msg::TopicSchema* CatalogEntry(const std::string& topic) {
  for (const auto& entry : msg::kTopicCatalog) {
    if (entry.topic == topic) return &entry;
  }
  return nullptr;
}

std::string Joined(const std::set<std::string>& names) {
  std::string text;
  for (const auto& name : names) text += (text.empty() ? "" : ", ") + name;
  return text.empty() ? "none" : text;
}

std::string Seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.3f", s);
  return text;
}

std::int64_t ToNs(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }

// Reads a payload as the build's type of its topic (the catalog's IDL, through the generic CDR
// decoder): a payload it refuses is no sample of the type, and the header's origin time is where
// the type puts it (not always first: MotorState starts with its key).
class TopicDecoder {
 public:
  explicit TopicDecoder(const ReplayedTopic& topic) {
    const msg::TopicSchema* entry = CatalogEntry(topic.topic);
    schema_.Parse(entry->idl, topic.topic);
    decoder_ = std::make_unique<cdr::Decoder>(schema_, entry->type_name);
    const auto& columns = decoder_->columns();
    for (std::uint32_t i = 0; i < columns.size(); ++i) {
      if (columns[i].name == "header.origin_time_ns") origin_column_ = i;
    }
    if (origin_column_ == kNoColumn) {
      throw ReplayError(topic.topic + ": type " + topic.type_name +
                        " has no header.origin_time_ns");
    }
    row_.reserve(columns.size());
  }

  // The sample's origin time, or nullopt when `data` is not a sample of the type.
  std::optional<std::int64_t> OriginTime(const std::uint8_t* data, std::size_t size) {
    try {
      decoder_->Decode(data, size, row_);
    } catch (const cdr::DecodeError&) {
      return std::nullopt;
    }
    for (const cdr::Cell& cell : row_) {
      if (cell.column == origin_column_) return cell.value.integer;
    }
    return std::nullopt;
  }

 private:
  static constexpr std::uint32_t kNoColumn = std::numeric_limits<std::uint32_t>::max();
  cdr::Schema schema_;
  std::unique_ptr<cdr::Decoder> decoder_;
  std::uint32_t origin_column_ = kNoColumn;
  std::vector<cdr::Cell> row_;
};

// One message waiting in the reorder buffer.
struct Pending {
  std::int64_t publish_ns = 0;
  std::uint64_t order = 0;  // file order, so equal times keep it
  std::size_t slot = 0;
  bool operator>(const Pending& o) const {
    return publish_ns != o.publish_ns ? publish_ns > o.publish_ns : order > o.order;
  }
};
struct Slot {
  std::size_t topic = 0;
  std::vector<std::uint8_t> data;  // reused: its capacity stays
};

// The reorder buffer and the pacing of one Run.
class Emitter {
 public:
  Emitter(const ReplayOptions& options, const std::vector<ReplayedTopic>& topics, Sink& sink,
          Clock& clock)
      : options_(options), sink_(sink), clock_(clock) {
    stats_.per_topic.resize(topics.size());
    for (const auto& topic : topics) decoders_.emplace_back(topic);
    free_.resize(topics.size());
  }

  // Holds a message; false when the replay is to stop.
  bool Add(std::size_t topic, std::int64_t publish_ns, std::uint64_t log_ns,
           const std::uint8_t* data, std::size_t size) {
    std::size_t slot;
    std::vector<std::size_t>& free = free_[topic];
    if (!free.empty()) {
      slot = free.back();
      free.pop_back();
    } else {
      slot = slots_.size();
      slots_.emplace_back();
    }
    slots_[slot].topic = topic;
    slots_[slot].data.assign(data, data + size);
    heap_.push_back({publish_ns, order_++, slot});
    std::push_heap(heap_.begin(), heap_.end(), std::greater<>());
    buffered_ += size;
    stats_.peak_buffered_bytes = std::max(stats_.peak_buffered_bytes, buffered_);
    return Release(static_cast<std::int64_t>(log_ns) - options_.reorder_window_ns);
  }

  // Sends every message published before `safe_ns` (and the earliest while over the byte bound).
  bool Release(std::int64_t safe_ns) {
    while (!heap_.empty() &&
           (heap_.front().publish_ns < safe_ns || buffered_ > options_.max_buffered_bytes)) {
      if (!EmitFront()) return false;
    }
    return true;
  }

  bool Flush() { return Release(std::numeric_limits<std::int64_t>::max()); }

  ReplayStats Finish() {
    stats_.wall_ns = started_ ? last_wall_ns_ - first_wall_ns_ : 0;
    return stats_;
  }

 private:
  bool EmitFront() {
    std::pop_heap(heap_.begin(), heap_.end(), std::greater<>());
    const Pending p = heap_.back();
    heap_.pop_back();
    Slot& slot = slots_[p.slot];
    buffered_ -= slot.data.size();
    free_[slot.topic].push_back(p.slot);

    const bool in_order = !started_ || p.publish_ns >= stats_.last_publish_ns;
    if (!started_) {
      started_ = true;
      first_wall_ns_ = clock_.NowNs();
      stats_.first_publish_ns = p.publish_ns;
    }
    const auto due =
        first_wall_ns_ +
        static_cast<std::int64_t>(std::llround(
            static_cast<double>(p.publish_ns - stats_.first_publish_ns) / options_.rate));
    if (!clock_.SleepUntilNs(due)) {
      stats_.stopped = true;
      return false;
    }
    last_wall_ns_ = clock_.NowNs();
    if (in_order) {
      stats_.max_late_ns = std::max(stats_.max_late_ns, last_wall_ns_ - due);
      stats_.last_publish_ns = p.publish_ns;
    } else {
      ++stats_.out_of_window;
    }
    ++stats_.messages;
    TopicCounts& counts = stats_.per_topic[slot.topic];
    const auto origin = decoders_[slot.topic].OriginTime(slot.data.data(), slot.data.size());
    if (origin && sink_.Publish(slot.topic, slot.data.data(), slot.data.size(), *origin)) {
      ++counts.published;
    } else {
      ++counts.invalid;
    }
    return true;
  }

  const ReplayOptions& options_;
  Sink& sink_;
  Clock& clock_;
  std::vector<TopicDecoder> decoders_;  // by topic
  std::vector<Slot> slots_;
  // Free slots per topic: a slot keeps to one topic, so its buffer has that topic's size.
  std::vector<std::vector<std::size_t>> free_;
  std::vector<Pending> heap_;  // a min-heap on (publish time, file order)
  std::size_t buffered_ = 0;
  std::uint64_t order_ = 0;
  bool started_ = false;
  std::int64_t first_wall_ns_ = 0, last_wall_ns_ = 0;
  ReplayStats stats_;
};

}  // namespace

std::string Validate(const ReplayOptions& o) {
  if (!(o.rate >= 0.01 && o.rate <= 100.0)) {
    return "--rate: " + Seconds(o.rate) + " is outside 0.01..100 (2 = twice as fast)";
  }
  if (!(o.start_s >= 0.0) || !std::isfinite(o.start_s)) {
    return "--start: " + Seconds(o.start_s) + " s; must be >= 0 (seconds from the first message)";
  }
  if (!std::isfinite(o.end_s) || (o.end_s >= 0.0 && o.end_s <= o.start_s)) {
    return "--end: " + Seconds(o.end_s) + " s; must be after --start (" + Seconds(o.start_s) +
           " s)";
  }
  if (o.reorder_window_ns < 0) return "reorder window: must be >= 0 ns";
  if (o.max_buffered_bytes == 0) return "reorder buffer: must hold at least one byte";
  return "";
}

Replayer::Replayer(const mcap::Reader& reader, std::string path, ReplayOptions options)
    : reader_(reader), path_(std::move(path)), options_(std::move(options)) {
  if (const std::string problem = Validate(options_); !problem.empty()) throw ReplayError(problem);
  std::set<std::string> in_file;
  for (const auto& [id, channel] : reader.channels()) in_file.insert(channel.topic);
  for (const auto& topic : options_.topics) {
    if (in_file.count(topic) == 0) {
      throw ReplayError("--topics: " + path_ + " has no channel of '" + topic +
                        "'; it has: " + Joined(in_file));
    }
    if (CatalogEntry(topic) == nullptr) {
      throw ReplayError("--topics: '" + topic + "' (in " + path_ +
                        ") is not a topic this build knows (idl/)");
    }
  }
  topic_of_channel_.assign(std::size_t{std::numeric_limits<std::uint16_t>::max()} + 1, -1);
  std::map<std::string, std::size_t> index;
  for (const auto& [id, channel] : reader.channels()) {
    const std::string name = path_ + ": channel " + std::to_string(id) + " (" + channel.topic + ")";
    const msg::TopicSchema* entry = CatalogEntry(channel.topic);
    if (entry == nullptr) {
      warnings_.push_back(name + ": not a topic this build knows (a newer recording?); skipped");
      continue;
    }
    if (!options_.topics.empty() && std::find(options_.topics.begin(), options_.topics.end(),
                                              channel.topic) == options_.topics.end()) {
      continue;
    }
    if (channel.message_encoding != "cdr") {
      throw ReplayError(name + ": message encoding '" + channel.message_encoding +
                        "' is not cdr (the serialized samples DDS carries)");
    }
    const auto schema = reader.schemas().find(channel.schema_id);
    const std::string schema_name = schema == reader.schemas().end() ? "" : schema->second.name;
    if (schema_name != entry->type_name) {
      throw ReplayError(name + ": schema '" + schema_name + "' is not the topic's type " +
                        std::string(entry->type_name));
    }
    auto [it, added] = index.emplace(channel.topic, topics_.size());
    if (added) topics_.push_back({channel.topic, std::string(entry->type_name), {}});
    topics_[it->second].channels.push_back(id);
    topic_of_channel_[id] = static_cast<int>(it->second);
  }
  if (topics_.empty()) {
    throw ReplayError(path_ +
                      ": no channel of a Tentacle topic to replay; it has: " + Joined(in_file));
  }

  // The file's first message by publish time: among those logged within the reorder window of
  // the first log time (a later one cannot have been published earlier).
  bool any = false;
  std::uint64_t first_log = 0;
  reader.ForEachMessage([&](const mcap::MessageView& m) {
    if (!any) first_log = m.log_time;
    if (any && static_cast<std::int64_t>(m.log_time - first_log) > options_.reorder_window_ns) {
      return false;
    }
    const auto t = static_cast<std::int64_t>(m.publish_time);
    file_start_ns_ = any ? std::min(file_start_ns_, t) : t;
    any = true;
    return true;
  });
  if (!any) throw ReplayError(path_ + ": no message to replay");
  const mcap::Statistics* stats = reader.statistics();
  if (stats != nullptr && file_start_ns_ + ToNs(options_.start_s) >
                              static_cast<std::int64_t>(stats->message_end_time)) {
    throw ReplayError(
        "--start: " + Seconds(options_.start_s) + " s is past the end of " + path_ +
        " (its messages span " +
        Seconds(static_cast<double>(static_cast<std::int64_t>(stats->message_end_time) -
                                    file_start_ns_) /
                1e9) +
        " s)");
  }
}

ReplayStats Replayer::Run(Sink& sink, Clock& clock) const {
  const std::int64_t from = file_start_ns_ + ToNs(options_.start_s);
  const std::int64_t to = options_.end_s < 0.0 ? std::numeric_limits<std::int64_t>::max()
                                               : file_start_ns_ + ToNs(options_.end_s);
  // No message logged this long before --start can be published after it.
  const std::int64_t seek = from - options_.reorder_window_ns;
  Emitter emitter(options_, topics_, sink, clock);
  bool go_on = true;
  reader_.ForEachMessageFrom(
      seek > 0 ? static_cast<std::uint64_t>(seek) : 0, [&](const mcap::MessageView& m) {
        const int topic = topic_of_channel_[m.channel_id];
        if (topic < 0) return true;
        const auto t = static_cast<std::int64_t>(m.publish_time);
        const auto log = static_cast<std::int64_t>(m.log_time);
        if (t >= from && t < to) {
          go_on = emitter.Add(static_cast<std::size_t>(topic), t, m.log_time, m.data, m.size);
        } else {
          go_on = emitter.Release(log - options_.reorder_window_ns);
        }
        // Past the end by the window: nothing later can be selected.
        return go_on && (to == std::numeric_limits<std::int64_t>::max() ||
                         log - options_.reorder_window_ns < to);
      });
  if (go_on) emitter.Flush();
  return emitter.Finish();
}

}  // namespace tentacle::replay
