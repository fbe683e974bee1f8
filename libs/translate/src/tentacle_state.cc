// TentacleState translator (tentacle_state.h).
#include "tentacle/translate/tentacle_state.h"

#include <algorithm>

namespace tentacle::translate {

void ToMsg(const TentacleState& s, msg::TentacleState& out) {
  out.motor_rotation_deg(static_cast<float>(s.motor_rotation_deg));
  out.zone(s.zone);
  out.zone_count(s.zone_count);
  out.at_max_coiling(s.at_max_coiling);
  out.at_full_extension(s.at_full_extension);
  out.cable_pull_mm(static_cast<float>(s.cable_pull_mm));
  out.tip_x_mm(static_cast<float>(s.tip_x_mm));
  out.tip_y_mm(static_cast<float>(s.tip_y_mm));
  out.point_count(static_cast<std::uint8_t>(std::min(s.point_count, kMaxShapePoints)));
  out.x_mm() = s.x_mm;
  out.y_mm() = s.y_mm;
}

TentacleState FromMsg(const msg::TentacleState& s) {
  TentacleState out;
  out.motor_rotation_deg = s.motor_rotation_deg();
  out.zone = s.zone();
  out.zone_count = s.zone_count();
  out.at_max_coiling = s.at_max_coiling();
  out.at_full_extension = s.at_full_extension();
  out.cable_pull_mm = s.cable_pull_mm();
  out.tip_x_mm = s.tip_x_mm();
  out.tip_y_mm = s.tip_y_mm();
  out.point_count = std::min<std::size_t>(s.point_count(), kMaxShapePoints);
  out.x_mm = s.x_mm();
  out.y_mm = s.y_mm();
  return out;
}

}  // namespace tentacle::translate
