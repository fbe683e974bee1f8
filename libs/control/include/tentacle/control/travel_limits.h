// Travel limits of the tentacle in motor rotation: never past maximum coiling (paper: the three
// haptic zones of 200 degrees, 600 degrees in all) nor past full extension (0 degrees, the rest
// position), and slower near both so the stop is not a jolt against the cable.
#pragma once

#include <string>

namespace tentacle::control {

struct TravelLimitsConfig {
  /// Motor rotation of the fully extended tentacle (the rest position), degrees.
  double extended_rotation_deg = 0.0;
  /// Motor rotation of maximum coiling, degrees (3 zones x 200 degrees).
  double max_coil_rotation_deg = 600.0;
  /// Within this distance of an end, the speed towards it is capped by a cap that falls
  /// linearly from max_velocity to creep speed at the end, degrees. 0 disables the slowing.
  double slow_margin_deg = 60.0;
  /// Lowest cap inside the margin, as a fraction of max_velocity, (0, 1]. Above 0 so the end is
  /// actually reached instead of approached forever.
  double creep_speed_fraction = 0.1;
  /// A rotation this close to an end counts as being at it (for the one-channel direction
  /// reversal), degrees.
  double at_limit_tolerance_deg = 1.0;

  /// Why this config is unusable, naming the field; empty when it is valid.
  std::string Validate() const;
};

/// `velocity_rad_s` (> 0 coils, < 0 uncoils) limited for the current `rotation_deg`: 0 towards
/// an end that is reached or passed, capped inside the slow margin, unchanged away from an end.
/// A non-finite rotation gives 0 (an unknown position must not move). Sets `*limited` (may be
/// null) when the result is smaller in magnitude than the request.
float LimitVelocity(float velocity_rad_s, double rotation_deg, float max_velocity_rad_s,
                    const TravelLimitsConfig& config, bool* limited = nullptr) noexcept;

}  // namespace tentacle::control
