// The recorder's logic, without DDS: samples handed over by the receiving threads (OnSample,
// allocation-free, never waiting for the disk) go through a SampleQueue to one writer thread that
// writes them to an MCAP file (tentacle::mcap::Writer): one schema per type (`omgidl`, the IDL
// text), one channel per topic (`cdr`), the session's metadata first, a chunk flushed at least
// every flush period (so a killed recorder loses at most that), and at Close the counts of every
// topic (written, lost before reception, dropped by the queue) as the "recording" metadata
// record. A failed write (a full disk, a removed folder) stops the recording: error() names the
// path; the rest of the process goes on. tentacle-record (services/record) wires it to raw
// readers.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "tentacle/mcap/writer.h"
#include "tentacle/recording/sample_queue.h"

namespace tentacle::recording {

/// One recorded topic: its channel and its type's schema.
struct RecordedTopic {
  std::string topic;      ///< channel topic, e.g. "tentacle/emg/raw"
  std::string type_name;  ///< schema name, fully qualified ("tentacle::msg::EmgFrame")
  std::string schema;     ///< IDL text (schema encoding omgidl)
};

/// A metadata record: its name and its key/value pairs.
using MetadataRecord = std::pair<std::string, std::map<std::string, std::string>>;

struct RecorderOptions {
  std::string output_path;
  mcap::Compression compression = mcap::Compression::kZstd;
  /// The hand-over ring: at the rig's ~5 000 samples/s (~1.5 MB/s) 64 MiB ride out a disk that
  /// stalls for half a minute.
  std::size_t queue_bytes = std::size_t{64} << 20;
  /// A chunk is written and flushed at least this often (a SIGKILL loses at most this much).
  std::chrono::milliseconds flush_period{1000};
  std::vector<MetadataRecord> metadata;  ///< written before the first message
  SampleQueue::Clock clock = nullptr;    ///< log time; nullptr: CLOCK_REALTIME
};

/// What the recorder did with one topic.
struct TopicCounts {
  std::string topic;
  std::uint64_t received = 0;  ///< handed to OnSample
  std::uint64_t lost = 0;      ///< missing before reception: gaps in the headers' sequences
  std::uint64_t dropped = 0;   ///< received but not recorded (the queue was full)
  std::uint64_t written = 0;   ///< in the file
};

class Recorder {
 public:
  /// Creates `options.output_path` (mcap::McapError naming it when it cannot), writes the
  /// schemas, channels and metadata, and starts the writer thread. Throws std::invalid_argument
  /// without topics.
  Recorder(std::vector<RecordedTopic> topics, RecorderOptions options);
  ~Recorder();  ///< Close(), errors logged
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Queues one sample of topics[`index`] as received: `data`/`size` its payload (encapsulation
  /// + CDR), `sequence` and `publish_time_ns` from its header, `lost_before` the samples its
  /// writer sent that never arrived just before it. Thread-safe, allocation-free, non-blocking.
  void OnSample(std::size_t index, std::uint64_t sequence, std::int64_t publish_time_ns,
                const std::uint8_t* data, std::size_t size, std::uint64_t lost_before) noexcept;

  /// Writes what is queued, the "recording" metadata (counts_metadata()) and the summary, and
  /// closes the file; idempotent. Throws mcap::McapError when the file cannot be completed (or
  /// the recording had already failed: error()).
  void Close();

  /// Why the recording stopped ("" while it records): a failed write, naming the path.
  std::string error() const;
  bool failed() const { return failed_.load(); }

  std::vector<TopicCounts> Counts() const;
  /// Counts() as the metadata record written at close: `<topic>.written|lost|dropped` and the
  /// totals `messages`, `lost`, `dropped`, `queue_peak_bytes`.
  MetadataRecord CountsMetadata() const;
  const std::string& path() const { return options_.output_path; }

 private:
  struct Counters {
    std::atomic<std::uint64_t> received{0};
    std::atomic<std::uint64_t> lost{0};
    std::atomic<std::uint64_t> dropped{0};
    std::atomic<std::uint64_t> written{0};
  };

  void WriteLoop();
  void Fail(const std::string& what);

  const std::vector<RecordedTopic> topics_;
  const RecorderOptions options_;
  std::unique_ptr<Counters[]> counters_;
  SampleQueue queue_;
  mcap::Writer writer_;
  std::vector<std::uint16_t> channel_ids_;  // by topic index

  std::atomic<bool> failed_{false};
  std::atomic<bool> stopping_{false};
  mutable std::mutex error_mutex_;
  std::string error_;
  std::mutex close_mutex_;
  bool closed_ = false;
  std::thread thread_;
};

}  // namespace tentacle::recording
