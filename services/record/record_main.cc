// tentacle-record: records every Tentacle topic of a domain (or --topics) to one MCAP file, each
// sample's payload as received (libs/recording; docs/recording.md, "Recorder"). Raw readers hand
// the samples to the recorder's queue on the DDS threads; its writer thread alone touches the
// file. SIGINT/SIGTERM close the file; a write error (a full disk) stops the recording with an
// error naming the path and exit 1, while the rest of the rig runs on: nothing waits for the
// recorder. `--recover FILE` completes a file a killed recorder left behind.
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "tentacle/app/service.h"
#include "tentacle/mcap/recover.h"
#include "tentacle/msg/topic_catalog.h"
#include "tentacle/recording/delivery_batcher.h"
#include "tentacle/recording/recorder.h"
#include "tentacle/recording/session_metadata.h"
#include "tentacle/transport/clock.h"

namespace {

namespace transport = tentacle::transport;
namespace recording = tentacle::recording;
namespace mcap = tentacle::mcap;

struct RecordOptions {
  std::string output, topics, compression = "zstd", scenario, user, metadata, config_files;
  std::string recover;
  int queue_mb = 64;
  int flush_ms = 1000;
  int batch_ms = -1;  // -1: 20 ms, or 0 on a secured domain
};

// The catalog's topics, all or those of --topics; "" or the first unknown one in `problem`.
std::vector<recording::RecordedTopic> SelectTopics(const std::string& list, std::string* problem) {
  std::vector<recording::RecordedTopic> topics;
  const auto wanted = recording::SplitList(list);
  for (const auto& name : wanted) {
    bool known = false;
    for (const auto& entry : tentacle::msg::kTopicCatalog) known |= entry.topic == name;
    if (!known) *problem = "--topics: '" + name + "' is not a Tentacle topic (idl/)";
  }
  for (const auto& entry : tentacle::msg::kTopicCatalog) {
    bool selected = wanted.empty();
    for (const auto& name : wanted) selected |= entry.topic == name;
    if (selected) {
      topics.push_back(
          {std::string(entry.topic), std::string(entry.type_name), std::string(entry.idl)});
    }
  }
  return topics;
}

std::string CheckOptions(const RecordOptions& o) {
  if (o.compression != "zstd" && o.compression != "none") {
    return "--compression: '" + o.compression + "' is neither zstd nor none";
  }
  if (o.queue_mb < 1 || o.queue_mb > 4096) return "--queue-mb: 1..4096";
  if (o.flush_ms < 10 || o.flush_ms > 1000) {
    return "--flush-ms: 10..1000 (a killed recorder loses at most this much)";
  }
  if (o.batch_ms < -1 || o.batch_ms > 100) {
    return "--batch-ms: 0..100 (0: a sample at a time; default 20, 0 when secured)";
  }
  std::string problem;
  SelectTopics(o.topics, &problem);
  return problem;
}

mcap::Compression CompressionOf(const RecordOptions& o) {
  return o.compression == "none" ? mcap::Compression::kNone : mcap::Compression::kZstd;
}

class RecordService {
 public:
  RecordService(tentacle::app::App& app, transport::Node& node,
                std::vector<recording::RecordedTopic> topics, recording::RecorderOptions options,
                int batch_ms)
      : app_(app), recorder_(topics, std::move(options)), batch_ms_(batch_ms) {
    for (std::size_t i = 0; i < topics.size(); ++i) {
      readers_.push_back(node.CreateRawReader(
          topics[i].topic,
          [this, i](const transport::SerializedSample& sample, const transport::ReceiveInfo& info) {
            const std::int64_t start_ns = transport::MonotonicNs();
            recorder_.OnSample(i, sample.header->sequence_number(), sample.header->source_time_ns(),
                               sample.data, sample.size, info.lost_before);
            if (batch_ms_ > 0) Batcher().AfterDelivery(start_ns);
          },
          transport::ObserverReaderOptions(topics[i].topic)));
    }
    spdlog::info("recording {} topic(s) to {}", topics.size(), recorder_.path());
  }

  int Run() {
    int code = 0;
    while (!app_.WaitFor(std::chrono::milliseconds(200))) {
      if (recorder_.failed()) {
        spdlog::error("recording stopped: {}", recorder_.error());
        code = 1;
        break;
      }
    }
    readers_.clear();  // no sample after this
    try {
      recorder_.Close();
    } catch (const std::exception& error) {
      if (code == 0) spdlog::error("recording stopped: {}", error.what());
      return 1;
    }
    std::uint64_t written = 0, lost = 0, dropped = 0;
    for (const auto& c : recorder_.Counts()) {
      written += c.written;
      lost += c.lost;
      dropped += c.dropped;
    }
    // The recorder's own cost on the rig (docs/benchmarks.md): CPU time over the run's length.
    const double cpu_s = transport::ProcessCpuSeconds();
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
    spdlog::info(
        "recorded {} message(s) to {} ({} lost before reception, {} dropped); CPU {:.2f} s in "
        "{:.1f} s ({:.1f} % of a core)",
        written, recorder_.path(), lost, dropped, cpu_s, wall_s, 100.0 * cpu_s / wall_s);
    return code;
  }

 private:
  // One batcher per receiving thread (the shared-memory port's, and UDP's for other hosts).
  recording::DeliveryBatcher& Batcher() const {
    return recording::DeliveryBatcher::ForThisThread(std::chrono::milliseconds(batch_ms_));
  }

  tentacle::app::App& app_;
  const std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  recording::Recorder recorder_;
  const int batch_ms_;
  std::vector<std::unique_ptr<transport::RawReader>> readers_;  // destroyed first
};

int Recover(const RecordOptions& o) {
  std::string out = o.output;
  if (out.empty()) {
    const std::string base =
        o.recover.size() > 5 && o.recover.rfind(".mcap") == o.recover.size() - 5
            ? o.recover.substr(0, o.recover.size() - 5)
            : o.recover;
    out = base + ".recovered.mcap";
  }
  mcap::WriterOptions options;
  options.compression = CompressionOf(o);
  try {
    const auto result = mcap::Recover(o.recover, out, options);
    spdlog::info("recovered {} message(s) in {} chunk(s) from {} into {} ({} byte(s) dropped)",
                 result.messages, result.chunks, o.recover, out, result.dropped_bytes);
    return 0;
  } catch (const std::exception& error) {
    spdlog::error("--recover: {}", error.what());
    return tentacle::app::kExitFailure;
  }
}

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-record",
                         "Records the topics of a domain, as received, to an MCAP file.");
  RecordOptions o;
  auto& f = app.flags();
  f.AddString("output", "the MCAP file (default: <scenario or tentacle>-<UTC time>.mcap here)",
              &o.output);
  f.AddString("topics", "comma list of topics to record (default: every Tentacle topic)",
              &o.topics);
  f.AddString("compression", "chunk compression: zstd or none", &o.compression);
  f.AddString("scenario", "the session's scenario file (recorded with its text)", &o.scenario);
  f.AddString("user", "the user profile name", &o.user);
  f.AddString("metadata", "comma list of key=value added to the session metadata", &o.metadata);
  f.AddString("config-files", "comma list of NAME=PATH: configs in use, recorded with their text",
              &o.config_files);
  f.AddInt("queue-mb", "MiB of samples held for a slow disk before any is dropped", &o.queue_mb);
  f.AddInt("flush-ms", "a chunk is written and flushed at least this often, ms", &o.flush_ms);
  f.AddInt("batch-ms",
           "the receive thread takes deliveries in batches this far apart, ms (0: one at a time; "
           "default 20, and 0 under DDS Security, where a batch's backlog overflows before it is "
           "taken)",
           &o.batch_ms);
  f.AddString("recover",
              "complete FILE, cut short by a killed recorder, into --output (default "
              "FILE.recovered.mcap), then exit",
              &o.recover);
  // No real time: the recorder is never essential, and at SCHED_FIFO 20 its readers starved the
  // simulated devices (ordinary processes). It runs at nice 0, as it costs ~5 % of a core in
  // batches (docs/recording.md): at nice 10 beside two busy processes it lagged past its queue.
  if (auto code = app.Parse(argc, argv)) return *code;
  if (!o.recover.empty()) return Recover(o);
  if (const std::string problem = CheckOptions(o); !problem.empty()) {
    spdlog::error("{}", problem);
    return tentacle::app::kExitUsage;
  }
  std::string ignored;
  auto topics = SelectTopics(o.topics, &ignored);
  recording::SessionInputs in;
  in.scenario_path = o.scenario;
  in.user = o.user;
  in.software_version = tentacle::app::Version();
  char host[256] = {0};
  gethostname(host, sizeof(host) - 1);
  in.host = host;
  in.start_time_ns = transport::RealtimeNs();
  for (const auto& topic : topics) in.topics.push_back(topic.topic);
  in.compression = o.compression;
  in.extra = recording::SplitList(o.metadata);
  in.config_files = recording::SplitList(o.config_files);
  recording::RecorderOptions options;
  try {
    options.metadata = recording::SessionMetadata(in);
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return tentacle::app::kExitUsage;
  }
  const std::string stem = o.scenario.empty() ? "tentacle" : recording::Stem(o.scenario);
  const std::string output =
      !o.output.empty() ? o.output : stem + "-" + recording::UtcCompact(in.start_time_ns) + ".mcap";
  options.output_path = std::filesystem::path(output).lexically_normal().string();
  // The folder is made here (build/recordings on a fresh clone); if it cannot be, creating the
  // file fails with an error naming it.
  std::error_code ignored_error;
  std::filesystem::create_directories(std::filesystem::path(options.output_path).parent_path(),
                                      ignored_error);
  options.compression = CompressionOf(o);
  options.queue_bytes = static_cast<std::size_t>(o.queue_mb) << 20;
  options.flush_period = std::chrono::milliseconds(o.flush_ms);
  return tentacle::app::RunWithNode(app, [&](transport::Node& node) {
    const int batch_ms = o.batch_ms >= 0 ? o.batch_ms : node.secured() ? 0 : 20;
    RecordService service(app, node, std::move(topics), std::move(options), batch_ms);
    return service.Run();
  });
}
