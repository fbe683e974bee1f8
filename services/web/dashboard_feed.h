// The dashboard's side of tentacle-web (docs/web.md): a JSON channel of the server on which a
// thread publishes the dashboard model's frames (libs/dashboard) at 25 Hz while a page watches,
// and the two sources that fill the model: the live domain (readers that exist only while the
// dashboard is watched) and a recording played back with play, pause, seek and rate.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "tentacle/dashboard/model.h"
#include "tentacle/mcap/reader.h"
#include "tentacle/monitor/health_board.h"
#include "tentacle/replay/replayer.h"
#include "tentacle/transport/node.h"
#include "tentacle/web/server.h"

namespace tentacle::web_service {

/// The dashboard's channel, beside the topics' own.
inline constexpr std::string_view kDashboardTopic = "tentacle/web/dashboard";
/// Its JSON schema (the frame's outline; docs/web.md describes the fields).
extern const char* const kDashboardSchema;

/// Where the model's "now" comes from: the wall clock live, the playback position in a recording.
class FeedClock {
 public:
  virtual ~FeedClock() = default;
  virtual double ModelNowS() = 0;         ///< Unix time, s (the samples' time base)
  virtual std::int64_t BoardNowNs() = 0;  ///< the health board's clock, ns
  /// Fields added to every frame ("playback"); null: none.
  virtual nlohmann::json Extra() { return nullptr; }
};

class DashboardFeed {
 public:
  /// Adds the dashboard channel to `server`. `domain` is shown with the health table.
  DashboardFeed(web::FoxgloveServer& server, dashboard::ModelOptions options, FeedClock& clock,
                int domain, double rate_hz = 25.0);
  ~DashboardFeed();
  DashboardFeed(const DashboardFeed&) = delete;
  DashboardFeed& operator=(const DashboardFeed&) = delete;

  std::uint32_t channel() const { return channel_; }
  /// Starts or stops the frame thread (the server's on_demand for channel()).
  void SetWatched(bool watched);

  /// One payload of `topic` (thread-safe; DDS threads or the player's).
  void Feed(std::string_view topic, const std::uint8_t* data, std::size_t size,
            std::uint64_t publication_id);
  /// A health writer's liveliness changed (live only).
  void OnLiveliness(std::uint64_t publication_id, bool alive);
  /// Forgets every sample, state and process (a seek).
  void Clear();

  std::uint64_t frames_sent() const { return frames_sent_.load(); }
  std::uint64_t undecodable() const { return undecodable_.load(); }

 private:
  void Loop();

  web::FoxgloveServer& server_;
  FeedClock& clock_;
  const int domain_;
  const std::chrono::nanoseconds period_;
  std::uint32_t channel_ = 0;
  std::mutex mutex_;  // the model and the board
  dashboard::DashboardModel model_;
  monitor::HealthBoard board_;
  std::mutex thread_mutex_;
  std::condition_variable wake_;
  bool running_ = false;
  std::thread thread_;
  std::atomic<std::uint64_t> frames_sent_{0}, undecodable_{0};
};

/// The live domain: while the dashboard is watched, one reader per drawn topic (the recorder's
/// observer QoS: the rig never waits for it) and one of the health topic with its liveliness
/// lease, so a process that dies turns GONE within the lease (500 ms).
class LiveSource : public FeedClock {
 public:
  explicit LiveSource(transport::Node& node) : node_(node) {}
  void Attach(DashboardFeed& feed) { feed_ = &feed; }
  /// On the server's thread: creates or destroys the readers.
  void SetWatched(bool watched);
  void Stop();  ///< destroys the readers for good (before the feed goes)

  double ModelNowS() override;
  std::int64_t BoardNowNs() override;

 private:
  transport::Node& node_;
  DashboardFeed* feed_ = nullptr;
  std::mutex mutex_;
  bool stopped_ = false;
  std::vector<std::unique_ptr<transport::RawReader>> readers_;
};

/// A recording played into the feed: the replayer's pacing (libs/replay) on a clock that can
/// pause, change rate and jump. It starts playing when the dashboard is first watched and stops
/// at the end of the file, paused there.
class RecordingSource : public FeedClock {
 public:
  /// Opens and validates `path` (mcap::McapError, replay::ReplayError: a file with nothing the
  /// dashboard draws).
  explicit RecordingSource(const std::string& path);
  ~RecordingSource() override;
  void Attach(DashboardFeed& feed) { feed_ = &feed; }
  void SetWatched(bool watched);
  void Stop();

  /// The controls: POST /api/playback with {"play": bool}, {"seek_s": s}, {"rate": r} (any
  /// together); GET /api/playback. Returns the HTTP reply (the status, or 400 naming the field).
  web::HttpReply Control(std::string_view method, const std::string& body);
  nlohmann::json Status();

  double ModelNowS() override;
  std::int64_t BoardNowNs() override;
  nlohmann::json Extra() override { return Status(); }

 private:
  class Clock;
  class Sink;
  void Run();
  double PositionLocked() const;

  std::string path_;
  mcap::Reader reader_;
  std::vector<std::string> topics_;
  std::int64_t file_start_ns_ = 0;
  double duration_s_ = 0.0;
  DashboardFeed* feed_ = nullptr;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool started_ = false, stopping_ = false, playing_ = false;
  double rate_ = 1.0;
  // The media time: position = base_position_s_ + (wall - base_wall) * rate while playing.
  double base_position_s_ = 0.0;
  std::chrono::steady_clock::time_point base_wall_{};
  std::uint64_t generation_ = 0;  // +1 per seek: the running replay stops at its next wait
  std::thread thread_;
};

}  // namespace tentacle::web_service
