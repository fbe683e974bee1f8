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
#include <sys/ioctl.h>
#include <time.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "tentacle/app/app.h"
#include "tentacle/app/realtime.h"
#include "tentacle/board/adc_recording.h"
#include "tentacle/board/emg_synth.h"
#include "tentacle/board/frame.h"
#include "tentacle/board/scenario_settings.h"
#include "tentacle/config/scenario.pb.h"
#include "tentacle/config/text_config.h"
#include "tentacle/serial/pty.h"

namespace {

constexpr const char* kProgram = "tentacle-sim-emg";
constexpr int kNominalBaud = 1'000'000;  // what the firmware sends at; a pty ignores it
// Frames whose deadline passed longer ago than this are dropped, as the board's small UART
// buffer would: the reader sees a gap and an overrun flag instead of a late burst.
constexpr double kMaxCatchUpS = 0.25;
// Output queue for a reader that does not keep up: whole frames only, then frames are dropped.
constexpr std::size_t kQueueBytes = 64 * 1024;
// At the end of a replay, wait this long at most for the reader to take the last bytes.
constexpr double kEndDrainS = 2.0;

volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_advance = 0;  // SIGUSR1 under --paced: the next phase

void OnSignal(int) { g_stop = 1; }
void OnAdvance(int) { g_advance = 1; }

std::int64_t NowNs(clockid_t clock) {
  timespec ts{};
  clock_gettime(clock, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void SleepUntil(std::int64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
  // A stop signal returns early (the loop checks g_stop); SIGUSR1 (--paced) sleeps on.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR && !g_stop) {
  }
}

void PrintLine(const nlohmann::ordered_json& line) {
  std::printf("%s\n", line.dump().c_str());
  std::fflush(stdout);
}

// Where the samples come from.
class Source {
 public:
  virtual ~Source() = default;
  /// The next sample of every channel; false at the end of a recording.
  virtual bool Next(std::uint16_t* counts, std::uint8_t& flags) = 0;
  /// Under --paced: ends the current phase; returns the label of the one that starts.
  virtual std::string AdvancePhase() { return {}; }
};

class SynthSource : public Source {
 public:
  SynthSource(const tentacle::board::SynthSettings& settings, bool paced) : synth_(settings) {
    synth_.set_operator_paced(paced);
  }
  bool Next(std::uint16_t* counts, std::uint8_t& flags) override {
    flags = tentacle::board::kFlagSynthetic;
    if (synth_.Next(counts)) flags |= tentacle::board::kFlagClipped;
    return true;
  }
  std::string AdvancePhase() override {
    synth_.AdvancePhase();
    // Channel 0's next phase names the step (the others run their own lists).
    std::size_t next = synth_.phase_index(0) + 1, seen = 0;
    for (const auto& phase : synth_.settings().phases) {
      if (phase.channel != 0) continue;
      if (seen++ == next) return phase.label.empty() ? "(unnamed)" : phase.label;
    }
    return "rest (the last phase has ended)";
  }

 private:
  tentacle::board::EmgSynth synth_;
};

class ReplaySource : public Source {
 public:
  ReplaySource(std::vector<std::uint16_t> counts, int channels, std::uint16_t max_count, bool loop)
      : counts_(std::move(counts)), channels_(channels), max_count_(max_count), loop_(loop) {}
  bool Next(std::uint16_t* counts, std::uint8_t& flags) override {
    if (index_ == counts_.size()) {
      if (!loop_) return false;
      index_ = 0;
    }
    const std::uint16_t value = counts_[index_++];
    flags = tentacle::board::kFlagReplayed;
    if (value == 0 || value == max_count_) flags |= tentacle::board::kFlagClipped;
    // A single-channel recording feeds every channel the same samples.
    for (int c = 0; c < channels_; ++c) counts[c] = value;
    return true;
  }

 private:
  std::vector<std::uint16_t> counts_;
  int channels_;
  std::uint16_t max_count_;
  bool loop_;
  std::size_t index_ = 0;
};

// Non-blocking writer of whole frames to the pty master.
class FrameQueue {
 public:
  FrameQueue() : bytes_(kQueueBytes) {}
  /// False (frame dropped) when the reader has fallen this far behind.
  bool Push(const tentacle::board::FrameBuffer& frame) {
    if (size_ + frame.size > bytes_.size()) return false;
    std::memcpy(bytes_.data() + size_, frame.data(), frame.size);
    size_ += frame.size;
    return true;
  }
  /// Writes what the pty takes now.
  void Drain(int fd) {
    std::size_t written = 0;
    while (written < size_) {
      const ssize_t n = ::write(fd, bytes_.data() + written, size_ - written);
      if (n > 0) {
        written += static_cast<std::size_t>(n);
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      break;  // EAGAIN: the slave's buffer is full; try again next tick
    }
    if (written > 0) {
      std::memmove(bytes_.data(), bytes_.data() + written, size_ - written);
      size_ -= written;
    }
  }
  std::size_t size() const { return size_; }

 private:
  std::vector<std::uint8_t> bytes_;
  std::size_t size_ = 0;
};

// Bytes written to the pty that no reader has taken yet.
int UnreadBytes(int slave_fd) {
  int pending = 0;
  if (slave_fd < 0 || ioctl(slave_fd, FIONREAD, &pending) != 0) return 0;
  return pending;
}

struct Options {
  std::string link;
  std::string scenario;
  std::string replay;
  double rate_hz = 0.0;
  int channels = 0;
  bool loop = false;
  bool paced = false;  // phases end at SIGUSR1, not on the clock
  double start_delay_s = 0.1;
  std::string start_at_ns;  // CLOCK_REALTIME of sample 0, shared with the other simulators
  double duration_s = 0.0;
  int seed = 0;  // 0: the scenario's
  int rt_priority = 80;  // a hardware stand-in: above every service (docs/realtime.md)
  std::string log_level = "info";
  bool help = false;
};

std::string Check(const Options& o) {
  if (o.link.empty()) return "--link is required";
  if (o.scenario.empty() && o.replay.empty()) return "--scenario or --replay is required";
  if (o.loop && o.replay.empty()) return "--loop needs --replay";
  if (o.paced && !o.replay.empty()) return "--paced needs --scenario (a replay has no phases)";
  if (o.rate_hz < 0.0) return "--rate must be > 0";
  if (o.channels < 0 || o.channels > tentacle::board::kMaxChannels) {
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
  if (o.seed < 0) return "--seed must be >= 0 (0: the scenario's)";
  if (std::string problem = tentacle::app::CheckRealtimePriority(o.rt_priority); !problem.empty()) {
    return problem;
  }
  return {};
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  tentacle::app::Flags flags;
  flags.AddString("link", "path of the symlink to the board's pty (e.g. /tmp/tentacle/emg)",
                  &o.link);
  flags.AddString("scenario", "scenario file (Protobuf text, deploy/scenarios/*.txtpb)",
                  &o.scenario);
  flags.AddString("replay", "replay this recording (Simple Text Format, one-column CSV)",
                  &o.replay);
  flags.AddDouble("rate", "sample rate, Hz; 0: the scenario's or the recording's", &o.rate_hz);
  flags.AddInt("channels", "channel count, 1..16; 0: the scenario's (replay: 1)", &o.channels);
  flags.AddBool("loop", "replay the recording again and again", &o.loop);
  flags.AddBool("paced",
                "each phase of the scenario lasts until SIGUSR1 (kill -USR1 PID), holding its "
                "end activation: a simulated user who follows the operator's prompts",
                &o.paced);
  flags.AddDouble("start-delay", "seconds from the start line to sample 0", &o.start_delay_s);
  flags.AddString("start-at-ns",
                  "CLOCK_REALTIME ns of sample 0 (scenario time zero shared with the other "
                  "simulators; replaces --start-delay)",
                  &o.start_at_ns);
  flags.AddDouble("duration", "seconds of stream, then stop; 0: until stopped", &o.duration_s);
  flags.AddInt("seed", "seed of the synthetic signal, replacing the scenario's (0: keep it)",
               &o.seed);
  // A board samples on its own clock: the simulated one keeps that pace under load only when it
  // is scheduled first.
  tentacle::app::AddRealtimeFlag(flags, &o.rt_priority);
  flags.AddString("log-level", "trace | debug | info | warn | error | off", &o.log_level);
  flags.AddBool("help", "print this help and exit", &o.help);
  const char* summary =
      "The acquisition board, simulated: framed sEMG at the sample rate on a pty.";
  std::string error = flags.Parse(argc, argv);
  if (error.empty() && o.help) {
    std::printf("%s", flags.Usage(kProgram, summary).c_str());
    return 0;
  }
  if (error.empty()) error = Check(o);
  if (error.empty() && spdlog::level::from_str(o.log_level) == spdlog::level::off &&
      o.log_level != "off") {
    error = "--log-level: '" + o.log_level + "' is not a log level";
  }
  if (!error.empty()) {
    std::fprintf(stderr, "%s: %s\n", kProgram, error.c_str());
    return 2;
  }
  tentacle::app::InitLogging("sim-emg", o.log_level);

  // Build the source before touching the pty, so a bad input leaves nothing behind.
  std::unique_ptr<Source> source;
  double rate_hz = 0.0;
  int channels = 0;
  int adc_bits = 0;
  std::uint64_t seed = 0;
  std::optional<std::uint64_t> total_frames;
  try {
    if (o.replay.empty()) {
      tentacle::board::SynthSettings settings =
          tentacle::board::LoadSynthSettings(o.scenario, o.rate_hz, o.channels);
      if (o.seed > 0) settings.seed = static_cast<std::uint64_t>(o.seed);
      rate_hz = settings.sample_rate_hz;
      channels = settings.channel_count;
      adc_bits = settings.adc_bits;
      seed = settings.seed;
      source = std::make_unique<SynthSource>(settings, o.paced);
      spdlog::info(
          "synthetic sEMG from {}: {} channel(s), {} Hz, {}-bit, seed {}, session {:.3f} s",
          o.scenario, channels, rate_hz, adc_bits, seed,
          tentacle::board::SessionDuration(settings.phases));
    } else {
      tentacle::config::Scenario scenario;  // defaults when no scenario is given
      if (!o.scenario.empty()) tentacle::config::LoadTextFile(o.scenario, scenario);
      tentacle::board::AdcRecording recording = tentacle::board::ReadAdcRecording(o.replay);
      rate_hz = o.rate_hz > 0.0                  ? o.rate_hz
                : recording.sample_rate_hz > 0.0 ? recording.sample_rate_hz
                                                 : scenario.emg().sample_rate_hz();
      channels = o.channels > 0 ? o.channels : 1;
      adc_bits =
          recording.adc_bits > 0 ? recording.adc_bits : static_cast<int>(scenario.emg().adc_bits());
      if (adc_bits < 1 || adc_bits > tentacle::board::kMaxAdcBits) {
        throw tentacle::board::RecordingError(o.replay + ": ADC bits " + std::to_string(adc_bits) +
                                              " outside 1..16");
      }
      const auto max_count = static_cast<std::uint16_t>((1u << adc_bits) - 1u);
      for (std::size_t i = 0; i < recording.counts.size(); ++i) {
        if (recording.counts[i] > max_count) {
          throw tentacle::board::RecordingError(o.replay + ": sample " + std::to_string(i) + " (" +
                                                std::to_string(recording.counts[i]) +
                                                ") does not fit " + std::to_string(adc_bits) +
                                                " bits");
        }
      }
      if (!o.loop) total_frames = recording.counts.size();
      spdlog::info("replaying {}: {} samples, {} Hz, {}-bit, {} channel(s){}", o.replay,
                   recording.counts.size(), rate_hz, adc_bits, channels, o.loop ? ", looped" : "");
      source =
          std::make_unique<ReplaySource>(std::move(recording.counts), channels, max_count, o.loop);
    }
    if (!(rate_hz > 0.0) || rate_hz > 20000.0) {
      throw tentacle::config::ConfigError("sample rate " + std::to_string(rate_hz) +
                                          " Hz is outside (0, 20000]");
    }
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }

  std::unique_ptr<tentacle::serial::Pty> pty;
  try {
    pty = std::make_unique<tentacle::serial::Pty>(o.link);
  } catch (const std::exception& e) {
    spdlog::error("cannot create the board's pty: {}", e.what());
    return 1;
  }
  // A second, never-read handle on the slave to see how much the reader has not taken yet.
  const int slave_probe =
      ::open(pty->slave_path().c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);

  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: the sleep returns at once
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  if (o.paced) {
    struct sigaction advance {};
    advance.sa_handler = OnAdvance;
    sigemptyset(&advance.sa_mask);
    advance.sa_flags = SA_RESTART;  // the next sample's deadline is kept
    sigaction(SIGUSR1, &advance, nullptr);
  }
  std::signal(SIGPIPE, SIG_IGN);  // stdout may be a pipe the test has closed

  // Sample 0 is acquired at start_mono_ns; its wall-clock time goes out in the start line.
  // A start time already past is no error: the samples before now are dropped as late, so
  // sample seq still belongs to scenario time seq / rate.
  const std::int64_t mono_now = NowNs(CLOCK_MONOTONIC);
  const std::int64_t real_now = NowNs(CLOCK_REALTIME);
  const auto delay_ns =
      o.start_at_ns.empty()
          ? static_cast<std::int64_t>(std::llround(o.start_delay_s * 1e9))
          : static_cast<std::int64_t>(std::strtoll(o.start_at_ns.c_str(), nullptr, 10)) - real_now;
  const std::int64_t start_mono_ns = mono_now + delay_ns;
  const std::int64_t start_real_ns = real_now + delay_ns;
  const double period_ns = 1e9 / rate_hz;
  const auto max_catch_up_frames = static_cast<std::uint64_t>(kMaxCatchUpS * rate_hz) + 1;
  const std::uint64_t duration_frames =
      o.duration_s > 0.0 ? static_cast<std::uint64_t>(std::llround(o.duration_s * rate_hz)) : 0;

  nlohmann::ordered_json start = {{"event", "start"},
                                  {"link", pty->device_path()},
                                  {"device", pty->slave_path()},
                                  {"mode", o.replay.empty() ? "synthetic" : "replay"},
                                  {"sample_rate_hz", rate_hz},
                                  {"channel_count", channels},
                                  {"adc_bits", adc_bits},
                                  {"samples_per_frame", 1},
                                  {"frame_bytes", tentacle::board::FrameSize(channels, 1)},
                                  {"baud", kNominalBaud},
                                  {"start_time_ns", start_real_ns}};
  if (o.replay.empty()) start["seed"] = seed;
  if (total_frames) start["frames"] = *total_frames;
  PrintLine(start);
  spdlog::info("streaming on {} (-> {}), sample 0 at {} ns", pty->device_path(), pty->slave_path(),
               start_real_ns);

  tentacle::app::EnterRealtime(o.rt_priority, "board clock");
  FrameQueue queue;
  tentacle::board::FrameHeader header;
  header.channel_count = channels;
  header.samples_per_channel = 1;
  header.adc_bits = adc_bits;
  std::array<std::uint16_t, tentacle::board::kMaxChannels> counts{};
  tentacle::board::FrameBuffer frame;
  std::uint64_t sent = 0, dropped_unread = 0, skipped_late = 0, late = 0;
  std::int64_t max_lateness_ns = 0;
  bool overrun = false;
  std::string reason = "signal";
  std::uint64_t seq = 0;
  for (;; ++seq) {
    if (g_stop) break;
    if (duration_frames > 0 && seq >= duration_frames) {
      reason = "duration";
      break;
    }
    const std::int64_t deadline_ns =
        start_mono_ns + static_cast<std::int64_t>(static_cast<double>(seq) * period_ns);
    SleepUntil(deadline_ns);
    if (g_stop) break;
    std::uint8_t frame_flags = 0;
    if (g_advance) {
      g_advance = 0;
      const std::string label = source->AdvancePhase();
      spdlog::info("SIGUSR1 at sample {}: phase '{}' starts", seq, label);
    }
    if (!source->Next(counts.data(), frame_flags)) {
      reason = "end of recording";
      break;
    }
    const std::int64_t lateness_ns = NowNs(CLOCK_MONOTONIC) - deadline_ns;
    max_lateness_ns = std::max(max_lateness_ns, lateness_ns);
    if (lateness_ns > static_cast<std::int64_t>(period_ns)) ++late;
    if (lateness_ns >
        static_cast<std::int64_t>(static_cast<double>(max_catch_up_frames) * period_ns)) {
      // Long stalled (SIGSTOP, a starved core): this sample is lost, as on the board.
      ++skipped_late;
      overrun = true;
      continue;
    }
    header.seq = static_cast<std::uint32_t>(seq);
    header.flags = frame_flags;
    if (overrun) header.flags |= tentacle::board::kFlagOverrun;
    tentacle::board::EncodeFrame(header, counts.data(), frame);
    if (queue.Push(frame)) {
      ++sent;
      overrun = false;
    } else {
      ++dropped_unread;
      overrun = true;
    }
    queue.Drain(pty->master_fd());
  }

  // Let the reader have the tail of a finished replay before the pty goes away.
  if (reason != "signal") {
    const std::int64_t give_up_ns =
        NowNs(CLOCK_MONOTONIC) + static_cast<std::int64_t>(kEndDrainS * 1e9);
    while (!g_stop && NowNs(CLOCK_MONOTONIC) < give_up_ns &&
           (queue.size() > 0 || UnreadBytes(slave_probe) > 0)) {
      queue.Drain(pty->master_fd());
      SleepUntil(NowNs(CLOCK_MONOTONIC) + 2'000'000);
    }
  }
  queue.Drain(pty->master_fd());
  if (queue.size() > 0) spdlog::warn("{} bytes were never taken by a reader", queue.size());
  if (slave_probe >= 0) ::close(slave_probe);
  PrintLine({{"event", "stop"},
             {"reason", reason},
             {"frames_sent", sent},
             {"frames_dropped_unread", dropped_unread},
             {"frames_skipped_late", skipped_late},
             {"late_frames", late},
             {"max_lateness_us", max_lateness_ns / 1000},
             {"last_seq", seq == 0 ? 0 : seq - 1}});
  spdlog::info(
      "stopped ({}): {} frames sent, {} dropped (reader behind), {} skipped (late), "
      "max lateness {} us",
      reason, sent, dropped_unread, skipped_late, max_lateness_ns / 1000);
  return 0;
}
