// The simulated board's clock: frames at absolute deadlines of the sample period, late samples
// dropped as the board's small UART buffer would, SIGINT/SIGTERM to stop and (under --paced)
// SIGUSR1 to end the scenario's phase, both through plain handlers that interrupt the sleep
// (no thread: the clock is the process's only loop).
#pragma once

#include <time.h>

#include <cstdint>
#include <string>

#include "frame_queue.h"
#include "sample_source.h"
#include "tentacle/serial/pty.h"

namespace tentacle::sim_emg {

std::int64_t NowNs(clockid_t clock);

/// Sleeps until `deadline_ns` on CLOCK_MONOTONIC; returns early on a stop signal.
void SleepUntil(std::int64_t deadline_ns);

/// SIGINT/SIGTERM request the stop; with `paced`, SIGUSR1 ends the current phase. SIGPIPE is
/// ignored (stdout may be a pipe its reader has closed).
void InstallSignalHandlers(bool paced);
bool StopRequested();

/// What the board clock did, for the stop line.
struct StreamStats {
  std::uint64_t sent = 0, dropped_unread = 0, skipped_late = 0, late = 0;
  std::uint64_t seq = 0;  ///< the first sample not sent
  std::int64_t max_lateness_ns = 0;
  std::string reason = "signal";  ///< or "duration", "end of recording"
};

/// One frame per sample period at absolute deadlines from `start_mono_ns` into `queue` and the
/// pty, until a stop signal, `duration_frames` (0: no limit) or the end of the source.
StreamStats Stream(SourceSetup& setup, serial::Pty& pty, std::int64_t start_mono_ns,
                   std::uint64_t duration_frames, FrameQueue& queue);

}  // namespace tentacle::sim_emg
