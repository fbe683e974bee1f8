// Clocks used by the transport: realtime for the times carried in headers (comparable across
// hosts with synchronised clocks), monotonic for gaps and rates (immune to clock steps).
#pragma once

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

}  // namespace tentacle::transport
