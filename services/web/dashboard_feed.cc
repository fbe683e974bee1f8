#include "dashboard_feed.h"

#include <algorithm>
#include <cmath>

#include <spdlog/spdlog.h>

#include "tentacle/dashboard/payload_feed.h"
#include "tentacle/recording/delivery_batcher.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/qos_table.h"

namespace tentacle::web_service {
namespace {

using Clock = std::chrono::steady_clock;

web::HttpReply Json(int status, const nlohmann::json& body) {
  web::HttpReply reply;
  reply.status = status;
  reply.headers = {{"Content-Type", "application/json"}, {"Cache-Control", "no-store"}};
  reply.body = body.dump();
  return reply;
}

}  // namespace

const char* const kDashboardSchema = R"json({
  "title": "tentacle-web dashboard frame (docs/web.md)",
  "type": "object",
  "properties": {
    "time": {"type": "number", "description": "Unix time of the frame, s"},
    "series": {"type": "object", "additionalProperties": {"type": "object",
      "properties": {"t": {"type": "array", "items": {"type": "number"}},
                     "v": {"type": "array", "items": {"type": "number"}}}}},
    "contacts": {"type": "array"},
    "state": {"type": "object"},
    "health": {"type": "object"},
    "playback": {"type": "object"}
  }
})json";

// ---------------------------------------------------------------------------------------------
DashboardFeed::DashboardFeed(web::FoxgloveServer& server, dashboard::ModelOptions options,
                             FeedClock& clock, int domain, double rate_hz)
    : server_(server),
      clock_(clock),
      domain_(domain),
      period_(static_cast<std::int64_t>(1e9 / rate_hz)),
      model_(std::move(options)) {
  channel_ = server_.AddChannel(kDashboardTopic, "json", "tentacle.web.DashboardFrame",
                                kDashboardSchema, "jsonschema");
}

DashboardFeed::~DashboardFeed() { SetWatched(false); }

void DashboardFeed::SetWatched(bool watched) {
  std::thread done;
  {
    std::lock_guard<std::mutex> lock(thread_mutex_);
    if (watched == running_) return;
    running_ = watched;
    if (watched) {
      thread_ = std::thread([this] { Loop(); });
      return;
    }
    done = std::move(thread_);
  }
  wake_.notify_all();
  if (done.joinable()) done.join();
}

void DashboardFeed::Loop() {
  auto next = Clock::now();
  auto next_health = next;
  std::string text;
  while (true) {
    {
      std::unique_lock<std::mutex> lock(thread_mutex_);
      if (wake_.wait_until(lock, next, [this] { return !running_; })) return;
    }
    const auto now = Clock::now();
    next += period_;
    if (next < now) next = now + period_;  // stalled: no burst of frames
    nlohmann::json frame;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (now >= next_health) {
        const std::int64_t board_now = clock_.BoardNowNs();
        board_.Tick(board_now);
        model_.SetHealth(board_.ToJson(domain_, board_now));
        // Every 250 ms: a process lost turns GONE on the page within a second, its lease (500 ms)
        // and this period together (at 500 ms a fresh-clone CI run showed it after 1.14 s).
        next_health = now + std::chrono::milliseconds(250);
      }
      frame = model_.TakeFrame(clock_.ModelNowS());
    }
    nlohmann::json extra = clock_.Extra();
    if (!extra.is_null()) frame["playback"] = std::move(extra);
    text = frame.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    server_.Publish(channel_, static_cast<std::uint64_t>(transport::RealtimeNs()),
                    reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    frames_sent_.fetch_add(1, std::memory_order_relaxed);
  }
}

void DashboardFeed::Feed(std::string_view topic, const std::uint8_t* data, std::size_t size,
                         std::uint64_t publication_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto result = dashboard::FeedPayload(model_, &board_, topic, data, size,
                                             clock_.BoardNowNs(), publication_id);
  if (result == dashboard::FeedResult::kUndecodable) {
    if (undecodable_.fetch_add(1) == 0) {
      spdlog::warn("dashboard: a sample of {} that is not of its type (ignored; counted)", topic);
    }
  }
}

void DashboardFeed::OnLiveliness(std::uint64_t publication_id, bool alive) {
  std::lock_guard<std::mutex> lock(mutex_);
  board_.OnLiveliness(publication_id, alive, clock_.BoardNowNs());
}

void DashboardFeed::Clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  model_.Clear();
  board_ = monitor::HealthBoard{};
}

// ---------------------------------------------------------------------------------------------
void LiveSource::SetWatched(bool watched) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (stopped_ || feed_ == nullptr) return;
  if (!watched) {
    readers_.clear();
    feed_->Clear();
    return;
  }
  if (!readers_.empty()) return;
  for (const std::string_view topic : dashboard::DrawnTopics()) {
    const bool health = topic == transport::topic::kHealth;
    transport::EndpointOptions options =
        health ? transport::EndpointOptions{} : transport::ObserverReaderOptions(topic);
    options.report_health = false;  // the live view watches; it does not clutter the table
    DashboardFeed* feed = feed_;
    readers_.push_back(node_.CreateRawReader(
        topic,
        [feed, topic](const transport::SerializedSample& s, const transport::ReceiveInfo& info) {
          const std::int64_t start_ns = transport::MonotonicNs();
          feed->Feed(topic, s.data, s.size, info.publication_id);
          // The recorder's batching of the receive threads' wake-ups (per thread: the topics
          // share them), for at most 20 ms of delay on a screen.
          recording::DeliveryBatcher::ForThisThread(std::chrono::milliseconds(20))
              .AfterDelivery(start_ns);
        },
        options));
    if (health) {
      readers_.back()->OnLiveliness([feed](std::uint64_t publication, bool alive) {
        feed->OnLiveliness(publication, alive);
      });
    }
  }
}

void LiveSource::Stop() {
  std::lock_guard<std::mutex> lock(mutex_);
  stopped_ = true;
  readers_.clear();
}

double LiveSource::ModelNowS() { return static_cast<double>(transport::RealtimeNs()) / 1e9; }
std::int64_t LiveSource::BoardNowNs() { return transport::MonotonicNs(); }

// ---------------------------------------------------------------------------------------------
// The replayer's clock: the media position (ns), which stands still while paused, runs at the
// rate while playing, and jumps on a seek (the running replay's wait then ends: false).
class RecordingSource::Clock final : public replay::Clock {
 public:
  Clock(RecordingSource& source, std::uint64_t generation)
      : source_(source), generation_(generation) {}
  std::int64_t NowNs() override {
    std::lock_guard<std::mutex> lock(source_.mutex_);
    return std::llround(source_.PositionLocked() * 1e9);
  }
  bool SleepUntilNs(std::int64_t time_ns) override {
    std::unique_lock<std::mutex> lock(source_.mutex_);
    while (true) {
      if (source_.stopping_ || source_.generation_ != generation_) return false;
      const double ahead_s = static_cast<double>(time_ns) / 1e9 - source_.PositionLocked();
      if (ahead_s <= 0) return true;
      if (!source_.playing_) {
        source_.wake_.wait(lock);
        continue;
      }
      const auto wait = std::chrono::duration<double>(std::min(ahead_s / source_.rate_, 0.1));
      source_.wake_.wait_for(lock, wait);
    }
  }

 private:
  RecordingSource& source_;
  const std::uint64_t generation_;
};

class RecordingSource::Sink final : public replay::Sink {
 public:
  Sink(RecordingSource& source, const std::vector<replay::ReplayedTopic>& topics)
      : source_(source), topics_(topics) {}
  bool Publish(std::size_t topic, const std::uint8_t* data, std::size_t size,
               std::int64_t) override {
    source_.feed_->Feed(topics_[topic].topic, data, size, 0);
    return true;
  }

 private:
  RecordingSource& source_;
  const std::vector<replay::ReplayedTopic>& topics_;
};

RecordingSource::RecordingSource(const std::string& path) : path_(path), reader_(path) {
  std::vector<std::string> in_file;
  for (const auto& [id, channel] : reader_.channels()) in_file.push_back(channel.topic);
  for (const std::string_view topic : dashboard::DrawnTopics()) {
    if (std::find(in_file.begin(), in_file.end(), topic) != in_file.end()) {
      topics_.emplace_back(topic);
    }
  }
  if (topics_.empty()) {
    throw replay::ReplayError(path +
                              ": no topic the dashboard draws (tentacle/emg/raw, "
                              "tentacle/actuation/motor_state, ...)");
  }
  replay::ReplayOptions options;
  options.topics = topics_;
  const replay::Replayer plan(reader_, path_, options);  // checks the channels and their types
  file_start_ns_ = plan.file_start_ns();
  if (const mcap::Statistics* stats = reader_.statistics();
      stats != nullptr && stats->message_end_time > static_cast<std::uint64_t>(file_start_ns_)) {
    duration_s_ = static_cast<double>(stats->message_end_time - file_start_ns_) / 1e9;
  }
  thread_ = std::thread([this] { Run(); });
}

RecordingSource::~RecordingSource() { Stop(); }

void RecordingSource::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void RecordingSource::SetWatched(bool watched) {
  if (!watched) return;  // it plays on: a page that comes back finds it where it would be
  std::lock_guard<std::mutex> lock(mutex_);
  if (started_) return;
  started_ = playing_ = true;
  base_wall_ = std::chrono::steady_clock::now();
  wake_.notify_all();
}

double RecordingSource::PositionLocked() const {
  if (!playing_) return base_position_s_;
  const double since =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - base_wall_).count();
  return std::min(base_position_s_ + since * rate_, duration_s_);
}

double RecordingSource::ModelNowS() {
  std::lock_guard<std::mutex> lock(mutex_);
  return (static_cast<double>(file_start_ns_) + PositionLocked() * 1e9) / 1e9;
}

std::int64_t RecordingSource::BoardNowNs() {
  std::lock_guard<std::mutex> lock(mutex_);
  return file_start_ns_ + std::llround(PositionLocked() * 1e9);
}

nlohmann::json RecordingSource::Status() {
  std::lock_guard<std::mutex> lock(mutex_);
  return {{"file", path_},
          {"position_s", PositionLocked()},
          {"duration_s", duration_s_},
          {"playing", playing_},
          {"rate", rate_},
          {"start_unix_s", static_cast<double>(file_start_ns_) / 1e9}};
}

web::HttpReply RecordingSource::Control(std::string_view method, const std::string& body) {
  if (method == "GET") return Json(200, Status());
  if (method != "POST") return Json(405, {{"error", "GET or POST only"}});
  const nlohmann::json request = nlohmann::json::parse(body, nullptr, false);
  if (!request.is_object()) return Json(400, {{"error", "the body is not a JSON object"}});
  for (const auto& [key, value] : request.items()) {
    if (key != "play" && key != "seek_s" && key != "rate") {
      return Json(400, {{"error", "unknown field '" + key + "' (play, seek_s, rate)"}});
    }
  }
  const auto number = [&](const char* key, double lo, double hi, double& out) -> std::string {
    if (!request.contains(key)) return "";
    const auto& v = request[key];
    if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < lo ||
        v.get<double>() > hi) {
      return std::string(key) + ": a number in " + std::to_string(lo) + ".." + std::to_string(hi);
    }
    out = v.get<double>();
    return "";
  };
  double seek = -1.0, rate = -1.0;
  std::string error = number("seek_s", 0.0, duration_s_, seek);
  if (error.empty()) error = number("rate", 0.1, 10.0, rate);
  if (error.empty() && request.contains("play") && !request["play"].is_boolean()) {
    error = "play: true or false";
  }
  if (!error.empty()) return Json(400, {{"error", error}});
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto now = std::chrono::steady_clock::now();
    base_position_s_ = PositionLocked();
    base_wall_ = now;
    if (rate > 0) rate_ = rate;
    bool play = playing_;
    if (request.contains("play")) play = request["play"].get<bool>();
    // Play at the end starts again from the beginning.
    if (play && !playing_ && seek < 0 && base_position_s_ >= duration_s_ - 1e-3) seek = 0.0;
    if (seek >= 0) {
      base_position_s_ = seek;
      ++generation_;
    }
    playing_ = play;
    started_ = true;
  }
  wake_.notify_all();
  return Json(200, Status());
}

void RecordingSource::Run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return stopping_ || started_; });
    if (stopping_) return;
    const std::uint64_t generation = generation_;
    const double start = std::min(PositionLocked(), std::max(0.0, duration_s_ - 1e-3));
    lock.unlock();
    feed_->Clear();
    bool ended = false;
    try {
      replay::ReplayOptions options;
      options.topics = topics_;
      options.start_s = start;
      const replay::Replayer replayer(reader_, path_, options);
      Clock clock(*this, generation);
      Sink sink(*this, replayer.topics());
      ended = !replayer.Run(sink, clock).stopped;
    } catch (const std::exception& error) {
      spdlog::warn("recording {}: {} (playback stopped at {:.1f} s)", path_, error.what(), start);
      ended = true;
    }
    lock.lock();
    if (stopping_) return;
    if (ended && generation == generation_) {
      // The end of the file: paused there, until a play (from the start) or a seek.
      base_position_s_ = duration_s_;
      playing_ = false;
      wake_.wait(lock, [&] { return stopping_ || generation_ != generation; });
    }
  }
}

}  // namespace tentacle::web_service
