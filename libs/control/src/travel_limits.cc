// End stops with a linear speed cap near each end.
#include "tentacle/control/travel_limits.h"

#include <algorithm>
#include <cmath>

#include "tentacle/config/text_config.h"

namespace tentacle::control {
std::string TravelLimitsConfig::Validate() const {
  if (!std::isfinite(extended_rotation_deg)) {
    return "extended_rotation_deg must be finite, got " +
           config::FormatValue(extended_rotation_deg);
  }
  if (!(std::isfinite(max_coil_rotation_deg) && max_coil_rotation_deg > extended_rotation_deg)) {
    return "max_coil_rotation_deg must be above extended_rotation_deg " +
           config::FormatValue(extended_rotation_deg) + ", got " +
           config::FormatValue(max_coil_rotation_deg);
  }
  const double travel_deg = max_coil_rotation_deg - extended_rotation_deg;
  if (!(slow_margin_deg >= 0.0 && slow_margin_deg <= travel_deg / 2.0)) {
    return "slow_margin_deg must be in [0, half the travel " +
           config::FormatValue(travel_deg / 2.0) + "], got " + config::FormatValue(slow_margin_deg);
  }
  if (!(creep_speed_fraction > 0.0 && creep_speed_fraction <= 1.0)) {
    return "creep_speed_fraction must be in (0, 1], got " +
           config::FormatValue(creep_speed_fraction);
  }
  if (!(at_limit_tolerance_deg >= 0.0 && at_limit_tolerance_deg < travel_deg / 2.0)) {
    return "at_limit_tolerance_deg must be in [0, half the travel " +
           config::FormatValue(travel_deg / 2.0) + "), got " +
           config::FormatValue(at_limit_tolerance_deg);
  }
  return {};
}

float LimitVelocity(float velocity_rad_s, double rotation_deg, float max_velocity_rad_s,
                    const TravelLimitsConfig& config, bool* limited) noexcept {
  float result = 0.0f;
  if (std::isfinite(rotation_deg) && std::isfinite(velocity_rad_s) && velocity_rad_s != 0.0f) {
    // Distance left towards the end the velocity points at.
    const double remaining_deg = velocity_rad_s > 0.0f
                                     ? config.max_coil_rotation_deg - rotation_deg
                                     : rotation_deg - config.extended_rotation_deg;
    if (remaining_deg > 0.0) {
      double cap_rad_s = static_cast<double>(max_velocity_rad_s);
      if (remaining_deg < config.slow_margin_deg) {
        cap_rad_s *= std::max(config.creep_speed_fraction, remaining_deg / config.slow_margin_deg);
      }
      const double speed_rad_s =
          std::min(static_cast<double>(std::fabs(velocity_rad_s)), cap_rad_s);
      result = static_cast<float>(std::copysign(speed_rad_s, static_cast<double>(velocity_rad_s)));
    }
  }
  if (limited != nullptr) *limited = std::fabs(result) < std::fabs(velocity_rad_s);
  return result;
}

}  // namespace tentacle::control
