// The logic of tentacle-replay, without DDS: which channels of an MCAP recording to republish
// (checked against the topic catalog generated from idl/), and the messages of those channels in
// publish-time order (the header's source time, MCAP's publish_time; not log_time, which carries
// the recorder's own batching delay), each handed to a Sink when its recorded time comes, paced by
// a Clock relative to the first message replayed and scaled by the rate.
//
// Memory stays bounded for a file of any length: the file is read chunk by chunk, and messages
// wait in a reorder buffer only until the log times read pass their publish time by the reorder
// window (a message is logged after it is published, and our recorder writes in reception order,
// so nothing later in the file can be published earlier than that); at most max_buffered_bytes of
// payload wait, the earliest going out when more would. A message that still comes after a later
// one went out is published at once and counted (out_of_window). --start seeks on the chunks'
// time ranges (mcap::Reader::ForEachMessageFrom): chunks before it are not decompressed again.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "tentacle/mcap/reader.h"

namespace tentacle::replay {

/// Bad options, or a file that cannot be replayed; the message names the flag or the channel.
class ReplayError : public std::runtime_error {
  using runtime_error::runtime_error;
};

struct ReplayOptions {
  double rate = 1.0;                ///< 0.01..100; 2 replays twice as fast
  std::vector<std::string> topics;  ///< empty: every channel of a topic this build knows
  double start_s = 0.0;             ///< from the file's first message (publish time), s, >= 0
  double end_s = -1.0;              ///< likewise; < 0: to the end of the file; else > start_s
  /// How much earlier than the log times read a later message may still have been published, ns.
  /// The recorder's log times trail the publish times by its batching delay (up to ~20 ms, more
  /// when the machine is busy): 1 s leaves room for a stalled recorder.
  std::int64_t reorder_window_ns = 1'000'000'000;
  /// Payload bytes the reorder buffer holds at most (the rig's ~1.5 MB/s need ~1.5 MB for 1 s).
  std::size_t max_buffered_bytes = std::size_t{64} << 20;
};

/// "" when `options` are usable, else the first problem, naming the flag ("--rate: ...").
std::string Validate(const ReplayOptions& options);

/// One topic to republish and the file's channels that carry it.
struct ReplayedTopic {
  std::string topic, type_name;
  std::vector<std::uint16_t> channels;
};

/// What one topic's messages became.
struct TopicCounts {
  std::uint64_t published = 0;
  /// Not a sample of the type (its header does not read, or the sink refused it): not published.
  std::uint64_t invalid = 0;
};

struct ReplayStats {
  std::vector<TopicCounts> per_topic;  ///< in topics() order
  std::uint64_t messages = 0;          ///< handed to the sink or counted invalid
  std::uint64_t out_of_window = 0;     ///< came after a later message went out (published at once)
  std::int64_t first_publish_ns = 0, last_publish_ns = 0;  ///< recorded times of the replayed
  std::int64_t wall_ns = 0;      ///< from the first replayed message to the last, on the Clock
  std::int64_t max_late_ns = 0;  ///< how late after its due time a message went out, at worst
  std::size_t peak_buffered_bytes = 0;
  bool stopped = false;  ///< the Clock asked to stop (SIGINT) before the end
};

/// Where replayed messages go (a raw writer per topic in tentacle-replay).
class Sink {
 public:
  virtual ~Sink() = default;
  /// Publishes the payload of a message of topics()[topic] with the recorded origin time; false
  /// when it is not a sample of the topic's type (nothing published).
  virtual bool Publish(std::size_t topic, const std::uint8_t* data, std::size_t size,
                       std::int64_t origin_time_ns) = 0;
};

/// Time for the pacing: a monotonic clock in ns.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::int64_t NowNs() = 0;
  /// Waits until NowNs() >= `time_ns`; false when the replay is to stop (SIGINT).
  virtual bool SleepUntilNs(std::int64_t time_ns) = 0;
};

class Replayer {
 public:
  /// Plans the replay of `reader`'s file (named `path` in errors). ReplayError when the options
  /// are bad, a topic of options.topics is not in the file (the message lists the ones it has)
  /// or not one this build knows, a channel to replay is not `cdr` or its schema is not the
  /// topic's catalog type, --start lies past the file's end, or nothing is left to replay. A
  /// channel of a topic this build does not know (a newer recording) is skipped: warnings().
  Replayer(const mcap::Reader& reader, std::string path, ReplayOptions options);

  const std::vector<ReplayedTopic>& topics() const { return topics_; }
  const std::vector<std::string>& warnings() const { return warnings_; }
  /// The publish time of the file's first message (every channel), ns: --start and --end count
  /// from it.
  std::int64_t file_start_ns() const { return file_start_ns_; }

  /// Replays the selected messages into `sink`, paced by `clock`; returns when done or stopped.
  /// Allocation-free per message once the reorder buffer has its size. McapError when a chunk
  /// does not read.
  ReplayStats Run(Sink& sink, Clock& clock) const;

 private:
  const mcap::Reader& reader_;
  std::string path_;
  ReplayOptions options_;
  std::vector<ReplayedTopic> topics_;
  std::vector<std::string> warnings_;
  std::vector<int> topic_of_channel_;  // by channel id; -1: not replayed
  std::int64_t file_start_ns_ = 0;
};

}  // namespace tentacle::replay
