// The calibrated map from an EMG envelope (ADC counts) to an activation in [0, 1].
//
// Built once from a stored CalibrationProfile (MVC or RVC) and then evaluated per sample:
// activation = clamp((envelope - rest) / (reference - rest) * reference_activation, 0, 1).
// For MVC reference_activation is 1, so the MVC level maps to full activation; for RVC the
// submaximal reference maps to the configured level and stronger contractions extrapolate up to 1.
#pragma once

#include "tentacle/config/calibration.pb.h"

namespace tentacle::calibration {

class ActivationMap {
 public:
  /// An uncalibrated map: every envelope maps to activation 0, so nothing moves until a profile
  /// is loaded.
  ActivationMap() = default;

  /// The map of `profile`. Throws std::invalid_argument naming the reason when the profile is
  /// unusable: rest_level or reference_level missing or not finite, reference_level <= rest_level,
  /// reference_activation outside (0, 1], an MVC profile whose reference_activation is not 1, or
  /// a negative or non-finite rest_spread.
  static ActivationMap FromProfile(const tentacle::config::CalibrationProfile& profile);

  /// Activation in [0, 1] of one envelope sample (ADC counts). NaN maps to 0; +inf to 1.
  float Map(float envelope) const noexcept;

  /// False for a default-constructed map.
  bool calibrated() const noexcept { return gain_per_count_ > 0.0f; }
  /// Envelope that maps to activation 0, ADC counts.
  float rest_level() const noexcept { return rest_level_; }
  /// Activation per ADC count above rest, 1/counts.
  float gain_per_count() const noexcept { return gain_per_count_; }

 private:
  ActivationMap(float rest_level, float gain_per_count)
      : rest_level_(rest_level), gain_per_count_(gain_per_count) {}

  float rest_level_ = 0.0f;
  float gain_per_count_ = 0.0f;
};

}  // namespace tentacle::calibration
