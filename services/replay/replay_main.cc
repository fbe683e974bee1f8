// tentacle-replay: republishes a recording's samples on their topics with their recorded timing,
// so that any service can be run against a recording (libs/replay; docs/recording.md, "Replay").
// One raw writer per topic, with the topic's QoS, restamps each header like a live writer and
// keeps the recorded origin time; the payload is as recorded. It waits (bounded) for every writer
// to match a reader before the first sample, paces on the samples' publish times (scaled by
// --rate), logs a summary at the end and exits 0; SIGINT/SIGTERM stop it cleanly.
//
// Exit codes: 0 done (or stopped); 1 bad input (a missing, foreign or corrupt file, a channel
// that cannot be replayed, a topic the file lacks); 2 bad command line.
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "tentacle/app/service.h"
#include "tentacle/mcap/reader.h"
#include "tentacle/recording/session_metadata.h"  // SplitList
#include "tentacle/replay/replayer.h"

namespace {

namespace transport = tentacle::transport;
namespace replay = tentacle::replay;
using Steady = std::chrono::steady_clock;

class WriterSink : public replay::Sink {
 public:
  bool Publish(std::size_t topic, const std::uint8_t* data, std::size_t size,
               std::int64_t origin_time_ns) override {
    return writers[topic]->Write(data, size, origin_time_ns);
  }
  std::vector<std::unique_ptr<transport::RawWriter>> writers;  // by topic
};

// Steady time; a sleep ends early, false, when SIGINT/SIGTERM asks the program to stop.
class AppClock : public replay::Clock {
 public:
  explicit AppClock(const tentacle::app::App& app) : app_(app) {}
  std::int64_t NowNs() override {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(Steady::now().time_since_epoch())
        .count();
  }
  bool SleepUntilNs(std::int64_t time_ns) override {
    if (app_.StopRequested()) return false;
    const std::int64_t wait_ns = time_ns - NowNs();
    return wait_ns <= 0 || !app_.WaitFor(std::chrono::nanoseconds(wait_ns));
  }

 private:
  const tentacle::app::App& app_;
};

int Replay(tentacle::app::App& app, transport::Node& node, const replay::Replayer& replayer,
           int wait_matched_ms) {
  WriterSink sink;
  for (const auto& topic : replayer.topics()) {
    sink.writers.push_back(node.CreateRawWriter(topic.topic));
  }
  // A freshly started service must not miss the start: every writer matched, within the bound.
  const auto deadline = Steady::now() + std::chrono::milliseconds(wait_matched_ms);
  for (std::size_t i = 0; i < sink.writers.size(); ++i) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Steady::now());
    if (!sink.writers[i]->WaitForMatched(1, std::max(left, std::chrono::milliseconds(0)))) {
      spdlog::warn("{}: no reader matched within --wait-matched-ms {}; replaying anyway",
                   replayer.topics()[i].topic, wait_matched_ms);
    }
  }
  AppClock clock(app);
  const replay::ReplayStats stats = replayer.Run(sink, clock);
  for (std::size_t i = 0; i < stats.per_topic.size(); ++i) {
    const auto& counts = stats.per_topic[i];
    spdlog::info("{}: {} message(s) replayed{}", replayer.topics()[i].topic, counts.published,
                 counts.invalid == 0 ? std::string()
                                     : fmt::format(", {} not a sample of {} (not published)",
                                                   counts.invalid, replayer.topics()[i].type_name));
  }
  spdlog::info(
      "replayed {} message(s){}: {:.3f} s of recording in {:.3f} s, at worst {:.3f} ms behind "
      "schedule; {} out of the reorder window, buffer peak {} bytes",
      stats.messages, stats.stopped ? " (stopped)" : "",
      static_cast<double>(stats.last_publish_ns - stats.first_publish_ns) / 1e9,
      static_cast<double>(stats.wall_ns) / 1e9, static_cast<double>(stats.max_late_ns) / 1e6,
      stats.out_of_window, stats.peak_buffered_bytes);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-replay",
                         "Republishes a recording's samples on their topics with their recorded "
                         "timing.");
  std::vector<std::string> files;
  std::string topics;
  replay::ReplayOptions options;
  int wait_matched_ms = 2000;
  auto& f = app.flags();
  f.AllowPositional("FILE", "the MCAP recording (tentacle-record's)", &files);
  f.AddDouble("rate", "replay speed, 0.01..100 (2 = twice as fast)", &options.rate);
  f.AddString("topics", "comma list of topics to replay (default: every Tentacle topic in FILE)",
              &topics);
  f.AddDouble("start", "replay from this many s after the file's first message", &options.start_s);
  f.AddDouble("end", "replay up to this many s after the file's first message (< 0: to the end)",
              &options.end_s);
  f.AddInt("wait-matched-ms", "wait at most this long for every writer to match a reader, ms",
           &wait_matched_ms);
  if (auto code = app.Parse(argc, argv)) return *code;
  if (files.size() != 1) return app.UsageError("give exactly one FILE (the MCAP recording)");
  options.topics = tentacle::recording::SplitList(topics);
  if (const std::string problem = replay::Validate(options); !problem.empty()) {
    return app.UsageError(problem);
  }
  if (wait_matched_ms < 0 || wait_matched_ms > 600000) {
    return app.UsageError("--wait-matched-ms: 0..600000");
  }
  // The whole file is read and checked before any DDS entity exists.
  std::unique_ptr<tentacle::mcap::Reader> reader;
  std::unique_ptr<replay::Replayer> replayer;
  try {
    reader = std::make_unique<tentacle::mcap::Reader>(files[0]);
    replayer = std::make_unique<replay::Replayer>(*reader, files[0], options);
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return tentacle::app::kExitFailure;
  }
  for (const auto& warning : replayer->warnings()) spdlog::warn("{}", warning);
  return tentacle::app::RunWithNode(
      app, [&](transport::Node& node) { return Replay(app, node, *replayer, wait_matched_ms); });
}
