// The simulator's CSV log of what every tactor does: one row per tactor that turns on, turns off
// or changes intensity, with the CLOCK_REALTIME time in seconds (µs resolution) and the cause.
// Flushed after every row, so a test or an experiment can read it live.
//
//   t_s,tactor,event,intensity,cause
//   1717600000.123456,1,on,255,command
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

namespace tentacle::sim_band {

class TactorLog {
 public:
  TactorLog() = default;
  ~TactorLog();
  TactorLog(const TactorLog&) = delete;
  TactorLog& operator=(const TactorLog&) = delete;

  /// Creates (truncates) `path` and writes the header; returns an error text or "".
  std::string Open(const std::string& path);

  /// Rows for every tactor (1-based) whose intensity differs between `before` and `after`.
  /// `cause`: command, timeout or shutdown. Returns the rows written.
  int Update(const std::uint8_t* before, const std::uint8_t* after, std::size_t tactors,
             const char* cause);

 private:
  std::FILE* file_ = nullptr;
};

/// CLOCK_REALTIME as "seconds.micros".
std::string RealtimeSeconds();

}  // namespace tentacle::sim_band
