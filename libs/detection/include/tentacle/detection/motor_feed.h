// What tentacle-detection gives its detector for one motor state, in one place so that every
// other view of the detector (the live dashboard, which draws its slope and threshold) feeds it
// the same: the bus read's time on the service's time base, the current, the goal velocity (a
// stalled tentacle slows just as a contact is confirmed, which must not end the motion; with
// coil_only an uncoiling goal counts as no motion) and the present velocity (motion
// compensation).
#pragma once

#include <cstdint>
#include <optional>

#include "tentacle/detection/contact_detector.h"

namespace tentacle::detection {

inline std::optional<Detection> FeedMotorState(ContactDetector& detector, std::int64_t start_ns,
                                               std::int64_t bus_time_ns, double current_ma,
                                               double goal_velocity_rad_s, double velocity_rad_s,
                                               bool coil_only) {
  const double t_s = static_cast<double>(bus_time_ns - start_ns) / 1e9;
  const double goal = coil_only && goal_velocity_rad_s < 0 ? 0.0 : goal_velocity_rad_s;
  return detector.Update(t_s, current_ma, goal, velocity_rad_s);
}

}  // namespace tentacle::detection
