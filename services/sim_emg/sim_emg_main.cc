// tentacle-sim-emg: the acquisition board, simulated. Streams board frames (libs/board, one
// sample per channel per frame) on a pty at the sample rate, paced by absolute deadlines, with
// synthetic sEMG from a scenario file (EmgSynth) or a replayed recording. On start it prints one
// JSON line on stdout with the link and the CLOCK_REALTIME time of sample 0; sample `seq` was
// acquired at start_time_ns + seq * 1e9 / sample_rate_hz. On stop it prints one more line with
// what it sent and dropped. With --paced a scenario's phases end only at SIGUSR1 (a simulated
// user who follows an operator's prompts, one signal per prompt). docs/acquisition-board.md.
//
// Exit codes: 0 stopped by SIGINT/SIGTERM, --duration or the end of a replay; 1 bad scenario or
// recording, or the pty could not be made; 2 bad command line.
#include <fcntl.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "board_clock.h"
#include "frame_queue.h"
#include "sample_source.h"
#include "tentacle/app/cli.h"
#include "tentacle/app/realtime.h"
#include "tentacle/board/frame.h"
#include "tentacle/serial/pty.h"

namespace {

using tentacle::sim_emg::FrameQueue;
using tentacle::sim_emg::NowNs;
using tentacle::sim_emg::SleepUntil;
using tentacle::sim_emg::StreamStats;

constexpr const char* kProgram = "tentacle-sim-emg";
constexpr int kNominalBaud = 1'000'000;  // what the firmware sends at; a pty ignores it
// At the end of a replay, wait this long at most for the reader to take the last bytes.
constexpr double kEndDrainS = 2.0;

void PrintLine(const nlohmann::ordered_json& line) {
  std::printf("%s\n", line.dump().c_str());
  std::fflush(stdout);
}

struct Options {
  std::string link;
  tentacle::sim_emg::SourceRequest source;
  double start_delay_s = 0.1;
  std::string start_at_ns;  // CLOCK_REALTIME of sample 0, shared with the other simulators
  double duration_s = 0.0;
  int rt_priority = 80;  // a hardware stand-in: above every service (docs/realtime.md)
};

void AddFlags(tentacle::app::Flags& flags, Options& o) {
  flags.AddString("link", "path of the symlink to the board's pty (e.g. /tmp/tentacle/emg)",
                  &o.link);
  flags.AddString("scenario", "scenario file (Protobuf text, deploy/scenarios/*.txtpb)",
                  &o.source.scenario);
  flags.AddString("replay", "replay this recording (Simple Text Format, one-column CSV)",
                  &o.source.replay);
  flags.AddDouble("rate", "sample rate, Hz; 0: the scenario's or the recording's",
                  &o.source.rate_hz);
  flags.AddInt("channels", "channel count, 1..16; 0: the scenario's (replay: 1)",
               &o.source.channels);
  flags.AddBool("loop", "replay the recording again and again", &o.source.loop);
  flags.AddBool("paced",
                "each phase of the scenario lasts until SIGUSR1 (kill -USR1 PID), holding its "
                "end activation: a simulated user who follows the operator's prompts",
                &o.source.paced);
  flags.AddDouble("start-delay", "seconds from the start line to sample 0", &o.start_delay_s);
  flags.AddString("start-at-ns",
                  "CLOCK_REALTIME ns of sample 0 (scenario time zero shared with the other "
                  "simulators; replaces --start-delay)",
                  &o.start_at_ns);
  flags.AddDouble("duration", "seconds of stream, then stop; 0: until stopped", &o.duration_s);
  flags.AddInt("seed", "seed of the synthetic signal, replacing the scenario's (0: keep it)",
               &o.source.seed);
  // A board samples on its own clock: the simulated one keeps that pace under load only when it
  // is scheduled first.
  tentacle::app::AddRealtimeFlag(flags, &o.rt_priority);
}

std::string Check(const Options& o) {
  const tentacle::sim_emg::SourceRequest& s = o.source;
  if (o.link.empty()) return "--link is required";
  if (s.scenario.empty() && s.replay.empty()) return "--scenario or --replay is required";
  if (s.loop && s.replay.empty()) return "--loop needs --replay";
  if (s.paced && !s.replay.empty()) return "--paced needs --scenario (a replay has no phases)";
  if (s.rate_hz < 0.0) return "--rate must be > 0";
  if (s.channels < 0 || s.channels > tentacle::board::kMaxChannels) {
    return "--channels must be 1..16";
  }
  if (o.start_delay_s < 0.0 || o.start_delay_s > 60.0) return "--start-delay must be 0..60 s";
  if (!o.start_at_ns.empty()) {
    char* end = nullptr;
    errno = 0;
    const long long value = std::strtoll(o.start_at_ns.c_str(), &end, 10);
    if (errno != 0 || *end != '\0' || value <= 0) {
      return "--start-at-ns: '" + o.start_at_ns + "' is not a positive integer (ns)";
    }
  }
  if (o.duration_s < 0.0) return "--duration must be >= 0";
  if (s.seed < 0) return "--seed must be >= 0 (0: the scenario's)";
  return tentacle::app::CheckRealtimePriority(o.rt_priority);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  tentacle::app::Cli cli(kProgram,
                         "The acquisition board, simulated: framed sEMG at the sample rate on a "
                         "pty.");
  AddFlags(cli.flags(), o);
  if (auto code = cli.Parse(argc, argv)) return *code;
  if (const std::string error = Check(o); !error.empty()) return cli.UsageError(error);

  // Build the source before touching the pty, so a bad input leaves nothing behind.
  tentacle::sim_emg::SourceSetup setup;
  try {
    setup = tentacle::sim_emg::MakeSource(o.source);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return tentacle::app::kExitFailure;
  }
  std::unique_ptr<tentacle::serial::Pty> pty;
  try {
    pty = std::make_unique<tentacle::serial::Pty>(o.link);
  } catch (const std::exception& e) {
    spdlog::error("cannot create the board's pty: {}", e.what());
    return tentacle::app::kExitFailure;
  }
  // A second, never-read handle on the slave to see how much the reader has not taken yet.
  const int slave_probe =
      ::open(pty->slave_path().c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  tentacle::sim_emg::InstallSignalHandlers(o.source.paced);

  // Sample 0 is acquired at start_mono_ns; its wall-clock time goes out in the start line.
  // A start time already past is no error: the samples before now are dropped as late, so
  // sample seq still belongs to scenario time seq / rate.
  const std::int64_t mono_now = NowNs(CLOCK_MONOTONIC);
  const std::int64_t real_now = NowNs(CLOCK_REALTIME);
  const auto delay_ns =
      o.start_at_ns.empty()
          ? static_cast<std::int64_t>(std::llround(o.start_delay_s * 1e9))
          : static_cast<std::int64_t>(std::strtoll(o.start_at_ns.c_str(), nullptr, 10)) - real_now;
  const std::int64_t start_real_ns = real_now + delay_ns;
  const std::uint64_t duration_frames =
      o.duration_s > 0.0 ? static_cast<std::uint64_t>(std::llround(o.duration_s * setup.rate_hz))
                         : 0;
  nlohmann::ordered_json start = {{"event", "start"},
                                  {"link", pty->device_path()},
                                  {"device", pty->slave_path()},
                                  {"mode", o.source.replay.empty() ? "synthetic" : "replay"},
                                  {"sample_rate_hz", setup.rate_hz},
                                  {"channel_count", setup.channels},
                                  {"adc_bits", setup.adc_bits},
                                  {"samples_per_frame", 1},
                                  {"frame_bytes", tentacle::board::FrameSize(setup.channels, 1)},
                                  {"baud", kNominalBaud},
                                  {"start_time_ns", start_real_ns}};
  if (o.source.replay.empty()) start["seed"] = setup.seed;
  if (setup.total_frames) start["frames"] = *setup.total_frames;
  PrintLine(start);
  spdlog::info("streaming on {} (-> {}), sample 0 at {} ns", pty->device_path(), pty->slave_path(),
               start_real_ns);

  tentacle::app::EnterRealtime(o.rt_priority, "board clock");
  FrameQueue queue;
  const StreamStats stats =
      tentacle::sim_emg::Stream(setup, *pty, mono_now + delay_ns, duration_frames, queue);

  // Let the reader have the tail of a finished replay before the pty goes away.
  if (stats.reason != "signal") {
    const std::int64_t give_up_ns =
        NowNs(CLOCK_MONOTONIC) + static_cast<std::int64_t>(kEndDrainS * 1e9);
    while (!tentacle::sim_emg::StopRequested() && NowNs(CLOCK_MONOTONIC) < give_up_ns &&
           (queue.size() > 0 || tentacle::sim_emg::UnreadBytes(slave_probe) > 0)) {
      queue.Drain(pty->master_fd());
      SleepUntil(NowNs(CLOCK_MONOTONIC) + 2'000'000);
    }
  }
  queue.Drain(pty->master_fd());
  if (queue.size() > 0) spdlog::warn("{} bytes were never taken by a reader", queue.size());
  if (slave_probe >= 0) ::close(slave_probe);
  PrintLine({{"event", "stop"},
             {"reason", stats.reason},
             {"frames_sent", stats.sent},
             {"frames_dropped_unread", stats.dropped_unread},
             {"frames_skipped_late", stats.skipped_late},
             {"late_frames", stats.late},
             {"max_lateness_us", stats.max_lateness_ns / 1000},
             {"last_seq", stats.seq == 0 ? 0 : stats.seq - 1}});
  spdlog::info(
      "stopped ({}): {} frames sent, {} dropped (reader behind), {} skipped (late), "
      "max lateness {} us",
      stats.reason, stats.sent, stats.dropped_unread, stats.skipped_late,
      stats.max_lateness_ns / 1000);
  return 0;
}
