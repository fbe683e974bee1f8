// TentacleState (the kinematics topic) <-> its plain struct: haptics writes it at 50 Hz (fixed
// arrays, nothing allocated), the session and the live views read it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "tentaclePubSubTypes.h"

namespace tentacle::translate {

inline constexpr std::size_t kMaxShapePoints = msg::kMaxShapePoints;

struct TentacleState {
  double motor_rotation_deg = 0.0;  ///< coiling motor rotation since rest
  std::uint8_t zone = 0;            ///< 0 at rest, 1..zone_count while coiling
  std::uint8_t zone_count = 0;
  bool at_max_coiling = false;
  bool at_full_extension = false;
  double cable_pull_mm = 0.0;
  double tip_x_mm = 0.0;
  double tip_y_mm = 0.0;
  std::size_t point_count = 0;  ///< centre-line points, base first; at most kMaxShapePoints
  std::array<float, kMaxShapePoints> x_mm{};
  std::array<float, kMaxShapePoints> y_mm{};
};

/// Fills every field of `out` but the header; a count beyond kMaxShapePoints is cut to it.
void ToMsg(const TentacleState& state, msg::TentacleState& out);
/// A malformed sample's count is cut to kMaxShapePoints.
TentacleState FromMsg(const msg::TentacleState& state);

}  // namespace tentacle::translate
