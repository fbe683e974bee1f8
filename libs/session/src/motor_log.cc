// The coiling servo's CSV (motor_log.h).
#include "tentacle/session/motor_log.h"

namespace tentacle::session {

bool MotorLog::Open(const std::string& path) {
  Close();
  file_ = std::fopen(path.c_str(), "w");
  if (file_ == nullptr) return false;
  std::fprintf(file_, "t_s,current_ma,velocity,rotation_deg,stop_reason,present_velocity\n");
  return true;
}

void MotorLog::Record(const MotorSample& m) {
  if (file_ == nullptr || m.motor_id != motor_id_ || m.bus_time_ns <= last_bus_time_ns_) return;
  last_bus_time_ns_ = m.bus_time_ns;
  std::fprintf(file_, "%.6f,%.2f,%.4f,%.2f,%d,%.4f\n",
               static_cast<double>(m.bus_time_ns - t0_ns_) / 1e9, m.current_ma,
               m.goal_velocity_rad_s, m.rotation_deg, m.stop_reason, m.velocity_rad_s);
}

void MotorLog::Close() {
  if (file_ != nullptr) std::fclose(file_);
  file_ = nullptr;
}

}  // namespace tentacle::session
