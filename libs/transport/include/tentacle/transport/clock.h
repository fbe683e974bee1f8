// Clocks used by the transport: realtime for the times carried in headers (comparable across
// hosts with synchronised clocks), monotonic for gaps and rates (immune to clock steps); and the
// process's CPU time, which observers (recorder, live view) report as their cost on the rig.
#pragma once

#include <time.h>

#include <chrono>
#include <cstdint>

namespace tentacle::transport {

inline std::int64_t RealtimeNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

inline std::int64_t MonotonicNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// CPU time (user + system) of the whole process so far, s.
inline double ProcessCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + static_cast<double>(t.tv_nsec) / 1e9;
}

}  // namespace tentacle::transport
