// The recorder's writer thread and its bookkeeping (recorder.h).
#include "tentacle/recording/recorder.h"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <stdexcept>

#include <spdlog/spdlog.h>

namespace tentacle::recording {
namespace {

constexpr std::chrono::milliseconds kBatchPeriod{50};

std::uint64_t RealtimeNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000'000ull +
         static_cast<std::uint64_t>(ts.tv_nsec);
}

mcap::WriterOptions WriterOptionsOf(const RecorderOptions& options) {
  mcap::WriterOptions writer;
  writer.compression = options.compression;
  return writer;
}

const std::vector<RecordedTopic>& Checked(const std::vector<RecordedTopic>& topics) {
  if (topics.empty()) throw std::invalid_argument("nothing to record: no topic");
  if (topics.size() > UINT16_MAX) throw std::invalid_argument("too many topics");
  return topics;
}

}  // namespace

Recorder::Recorder(std::vector<RecordedTopic> topics, RecorderOptions options)
    : topics_(Checked(topics)),
      options_(std::move(options)),
      counters_(std::make_unique<Counters[]>(topics_.size())),
      queue_(options_.queue_bytes, options_.clock != nullptr ? options_.clock : &RealtimeNs),
      writer_(options_.output_path, WriterOptionsOf(options_)) {
  std::map<std::string, std::uint16_t> schema_ids;  // one schema per type
  for (const auto& topic : topics_) {
    auto found = schema_ids.find(topic.type_name);
    if (found == schema_ids.end()) {
      found =
          schema_ids
              .emplace(topic.type_name, writer_.AddSchema(topic.type_name, "omgidl", topic.schema))
              .first;
    }
    channel_ids_.push_back(
        writer_.AddChannel(found->second, topic.topic, "cdr", {{"type_name", topic.type_name}}));
  }
  for (const auto& [name, values] : options_.metadata) writer_.AddMetadata(name, values);
  writer_.FlushChunk();  // the schemas, channels and metadata are on disk before any sample
  thread_ = std::thread([this] { WriteLoop(); });
}

Recorder::~Recorder() {
  try {
    Close();
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
  }
}

void Recorder::OnSample(std::size_t index, std::uint64_t sequence, std::int64_t publish_time_ns,
                        const std::uint8_t* data, std::size_t size,
                        std::uint64_t lost_before) noexcept {
  if (index >= topics_.size()) return;
  Counters& counters = counters_[index];
  counters.received.fetch_add(1, std::memory_order_relaxed);
  if (lost_before > 0) counters.lost.fetch_add(lost_before, std::memory_order_relaxed);
  // MCAP's sequence is 32 bits: the header's low bits (the publisher's counter).
  if (failed_.load(std::memory_order_relaxed) ||
      !queue_.Push(static_cast<std::uint16_t>(index), static_cast<std::uint32_t>(sequence),
                   static_cast<std::uint64_t>(publish_time_ns), data, size)) {
    counters.dropped.fetch_add(1, std::memory_order_relaxed);
  }
}

void Recorder::WriteLoop() {
  // Disk and compression never compete with the real-time threads of the process.
  sched_param normal{};
  pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
  if (!queue_.Prefault()) spdlog::debug("recorder: the kernel cannot prefault the queue");
  SampleQueue::Item item;
  auto next_flush = std::chrono::steady_clock::now() + options_.flush_period;
  bool unflushed = false;
  try {
    while (true) {
      // Wakes every 50 ms at most (or when the queue fills up) and writes what came meanwhile.
      const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(
          next_flush - std::chrono::steady_clock::now());
      if (queue_.Pop(item, std::clamp(wait, std::chrono::milliseconds(0), kBatchPeriod))) {
        writer_.Write(channel_ids_[item.channel], item.sequence, item.log_time_ns,
                      item.publish_time_ns, item.data.data(), item.data.size());
        counters_[item.channel].written.fetch_add(1, std::memory_order_relaxed);
        unflushed = true;
      } else if (stopping_.load()) {
        break;  // woken and empty
      }
      if (std::chrono::steady_clock::now() >= next_flush) {
        if (unflushed) writer_.FlushChunk();
        unflushed = false;
        next_flush = std::chrono::steady_clock::now() + options_.flush_period;
      }
    }
  } catch (const std::exception& error) {
    Fail(error.what());
  }
}

void Recorder::Fail(const std::string& what) {
  {
    std::lock_guard<std::mutex> lock(error_mutex_);
    if (error_.empty()) error_ = what;
  }
  failed_.store(true);
}

void Recorder::Close() {
  std::lock_guard<std::mutex> lock(close_mutex_);
  if (closed_) return;
  closed_ = true;
  stopping_.store(true);
  queue_.Wake();
  if (thread_.joinable()) thread_.join();
  if (failed_.load()) {
    // What was flushed stays readable (tentacle-record --recover completes it).
    throw mcap::McapError(error());
  }
  try {
    const MetadataRecord counts = CountsMetadata();
    writer_.AddMetadata(counts.first, counts.second);
    writer_.Close();
  } catch (const std::exception& error) {
    Fail(error.what());
    throw mcap::McapError(error.what());
  }
}

std::string Recorder::error() const {
  std::lock_guard<std::mutex> lock(error_mutex_);
  return error_;
}

std::vector<TopicCounts> Recorder::Counts() const {
  std::vector<TopicCounts> counts;
  counts.reserve(topics_.size());
  for (std::size_t i = 0; i < topics_.size(); ++i) {
    TopicCounts c;
    c.topic = topics_[i].topic;
    c.received = counters_[i].received.load();
    c.lost = counters_[i].lost.load();
    c.dropped = counters_[i].dropped.load();
    c.written = counters_[i].written.load();
    counts.push_back(std::move(c));
  }
  return counts;
}

MetadataRecord Recorder::CountsMetadata() const {
  MetadataRecord record{"recording", {}};
  std::uint64_t messages = 0, lost = 0, dropped = 0;
  for (const auto& c : Counts()) {
    record.second[c.topic + ".written"] = std::to_string(c.written);
    record.second[c.topic + ".lost"] = std::to_string(c.lost);
    record.second[c.topic + ".dropped"] = std::to_string(c.dropped);
    messages += c.written;
    lost += c.lost;
    dropped += c.dropped;
  }
  record.second["messages"] = std::to_string(messages);
  record.second["lost"] = std::to_string(lost);
  record.second["dropped"] = std::to_string(dropped);
  record.second["queue_peak_bytes"] = std::to_string(queue_.peak_bytes());
  return record;
}

}  // namespace tentacle::recording
