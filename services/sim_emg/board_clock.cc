// The board clock of tentacle-sim-emg.
#include "board_clock.h"

#include <signal.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <csignal>

#include <spdlog/spdlog.h>

#include "tentacle/board/frame.h"

namespace tentacle::sim_emg {
namespace {

// Frames whose deadline passed longer ago than this are dropped, as the board's small UART
// buffer would: the reader sees a gap and an overrun flag instead of a late burst.
constexpr double kMaxCatchUpS = 0.25;

volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_advance = 0;  // SIGUSR1 under --paced: the next phase

void OnSignal(int) { g_stop = 1; }
void OnAdvance(int) { g_advance = 1; }

}  // namespace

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

void InstallSignalHandlers(bool paced) {
  struct sigaction action {};
  action.sa_handler = OnSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: the sleep returns at once
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  if (paced) {
    struct sigaction advance {};
    advance.sa_handler = OnAdvance;
    sigemptyset(&advance.sa_mask);
    advance.sa_flags = SA_RESTART;  // the next sample's deadline is kept
    sigaction(SIGUSR1, &advance, nullptr);
  }
  std::signal(SIGPIPE, SIG_IGN);  // stdout may be a pipe the test has closed
}

bool StopRequested() { return g_stop != 0; }

StreamStats Stream(SourceSetup& setup, serial::Pty& pty, std::int64_t start_mono_ns,
                   std::uint64_t duration_frames, FrameQueue& queue) {
  const double period_ns = 1e9 / setup.rate_hz;
  const auto max_catch_up_frames = static_cast<std::uint64_t>(kMaxCatchUpS * setup.rate_hz) + 1;
  board::FrameHeader header;
  header.channel_count = setup.channels;
  header.samples_per_channel = 1;
  header.adc_bits = setup.adc_bits;
  std::array<std::uint16_t, board::kMaxChannels> counts{};
  board::FrameBuffer frame;
  StreamStats stats;
  bool overrun = false;
  for (std::uint64_t& seq = stats.seq;; ++seq) {
    if (g_stop) break;
    if (duration_frames > 0 && seq >= duration_frames) {
      stats.reason = "duration";
      break;
    }
    const std::int64_t deadline_ns =
        start_mono_ns + static_cast<std::int64_t>(static_cast<double>(seq) * period_ns);
    SleepUntil(deadline_ns);
    if (g_stop) break;
    std::uint8_t frame_flags = 0;
    if (g_advance) {
      g_advance = 0;
      const std::string label = setup.source->AdvancePhase();
      spdlog::info("SIGUSR1 at sample {}: phase '{}' starts", seq, label);
    }
    if (!setup.source->Next(counts.data(), frame_flags)) {
      stats.reason = "end of recording";
      break;
    }
    const std::int64_t lateness_ns = NowNs(CLOCK_MONOTONIC) - deadline_ns;
    stats.max_lateness_ns = std::max(stats.max_lateness_ns, lateness_ns);
    if (lateness_ns > static_cast<std::int64_t>(period_ns)) ++stats.late;
    if (lateness_ns >
        static_cast<std::int64_t>(static_cast<double>(max_catch_up_frames) * period_ns)) {
      // Long stalled (SIGSTOP, a starved core): this sample is lost, as on the board.
      ++stats.skipped_late;
      overrun = true;
      continue;
    }
    header.seq = static_cast<std::uint32_t>(seq);
    header.flags = frame_flags;
    if (overrun) header.flags |= board::kFlagOverrun;
    board::EncodeFrame(header, counts.data(), frame);
    if (queue.Push(frame)) {
      ++stats.sent;
      overrun = false;
    } else {
      ++stats.dropped_unread;
      overrun = true;
    }
    queue.Drain(pty.master_fd());
  }
  return stats;
}

}  // namespace tentacle::sim_emg
