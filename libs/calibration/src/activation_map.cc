// Profile validation and the per-sample envelope-to-activation map.
#include "tentacle/calibration/activation_map.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "tentacle/config/text_config.h"

namespace tentacle::calibration {
namespace {

[[noreturn]] void Unusable(const tentacle::config::CalibrationProfile& profile,
                           const std::string& why) {
  std::string who = "calibration profile";
  if (profile.has_user()) who += " of '" + profile.user() + "'";
  who += " channel " + std::to_string(profile.channel());
  throw std::invalid_argument(who + ": " + why);
}

}  // namespace

ActivationMap ActivationMap::FromProfile(const tentacle::config::CalibrationProfile& profile) {
  using tentacle::config::CalibrationProfile;
  if (!profile.has_rest_level()) Unusable(profile, "rest_level is missing");
  if (!profile.has_reference_level()) Unusable(profile, "reference_level is missing");
  const double rest = profile.rest_level();
  const double reference = profile.reference_level();
  const double reference_activation = profile.reference_activation();
  if (!std::isfinite(rest)) Unusable(profile, "rest_level is " + config::FormatValue(rest));
  if (!std::isfinite(reference))
    Unusable(profile, "reference_level is " + config::FormatValue(reference));
  if (!(reference > rest)) {
    Unusable(profile, "reference_level " + config::FormatValue(reference) +
                          " is not above rest_level " + config::FormatValue(rest));
  }
  // Written as a negated range test so that NaN fails it too.
  if (!(reference_activation > 0.0 && reference_activation <= 1.0)) {
    Unusable(profile, "reference_activation " + config::FormatValue(reference_activation) +
                          " is outside (0, 1]");
  }
  if (profile.method() == CalibrationProfile::MVC && reference_activation != 1.0) {
    Unusable(profile, "method MVC needs reference_activation 1, got " +
                          config::FormatValue(reference_activation));
  }
  if (profile.has_rest_spread() &&
      !(profile.rest_spread() >= 0.0 && std::isfinite(profile.rest_spread()))) {
    Unusable(profile, "rest_spread " + config::FormatValue(profile.rest_spread()) +
                          " is not a finite value >= 0");
  }
  const double gain = reference_activation / (reference - rest);
  if (!(gain > 0.0) || !std::isfinite(gain)) {
    Unusable(profile, "reference_level and rest_level are too close to divide by");
  }
  return ActivationMap(static_cast<float>(rest), static_cast<float>(gain));
}

float ActivationMap::Map(float envelope) const noexcept {
  const float activation = (envelope - rest_level_) * gain_per_count_;
  // Negated comparisons send NaN (input NaN, or inf * 0 when uncalibrated) to 0.
  if (!(activation > 0.0f)) return 0.0f;
  if (activation > 1.0f) return 1.0f;
  return activation;
}

}  // namespace tentacle::calibration
