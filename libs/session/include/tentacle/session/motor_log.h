// The coiling servo's readings as CSV (tentacle-session --motor-csv; tentacle-detect reads it):
// t_s,current_ma,velocity,rotation_deg,stop_reason,present_velocity, with t_s from the scenario's
// time zero and velocity the goal. One row per bus reading: samples that carry no new one
// (actuation not active repeats its last reading) are left out, so t_s always increases.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

#include "tentacle/session/session_recorder.h"

namespace tentacle::session {

class MotorLog {
 public:
  MotorLog(std::int64_t t0_ns, std::uint32_t motor_id) : t0_ns_(t0_ns), motor_id_(motor_id) {}
  ~MotorLog() { Close(); }
  MotorLog(const MotorLog&) = delete;
  MotorLog& operator=(const MotorLog&) = delete;

  /// Creates `path` and writes the header; false when it cannot be written.
  bool Open(const std::string& path);
  /// Appends `sample` when it is a new reading of the motor; nothing when the log is not open.
  void Record(const MotorSample& sample);
  void Close();

 private:
  std::int64_t t0_ns_;
  std::uint32_t motor_id_;
  std::FILE* file_ = nullptr;
  std::int64_t last_bus_time_ns_ = 0;
};

}  // namespace tentacle::session
