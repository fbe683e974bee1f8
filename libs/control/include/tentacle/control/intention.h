// Intention detection: is the user asking for a movement? A threshold on the calibrated
// activation (paper: 0.3 of MVC) with an optional release hysteresis, so an activation
// dithering around the threshold does not make the intention chatter.
#pragma once

#include <string>

namespace tentacle::control {

struct IntentionConfig {
  /// Activation at or above which a movement is intended, (0, 1). The paper's 0.3.
  float threshold = 0.3f;
  /// An intention ends only when the activation falls below threshold - hysteresis,
  /// [0, threshold). 0 is the paper's plain threshold.
  float hysteresis = 0.05f;

  /// Why this config is unusable, naming the field; empty when it is valid.
  std::string Validate() const;
};

/// Schmitt trigger on one channel's activation. Not thread-safe; one per channel.
class IntentionDetector {
 public:
  /// Throws std::invalid_argument with config.Validate()'s reason.
  explicit IntentionDetector(const IntentionConfig& config = {});

  /// Feeds one activation in [0, 1] and returns whether an intention is active. NaN counts as
  /// no activation (it ends an intention).
  bool Update(float activation) noexcept;

  bool active() const noexcept { return active_; }
  void Reset() noexcept { active_ = false; }
  const IntentionConfig& config() const noexcept { return config_; }

 private:
  IntentionConfig config_;
  bool active_ = false;
};

/// The paper's proportional law: 0 at or below `threshold`, rising linearly to
/// `max_velocity_rad_s` at activation 1 (and held there above 1). NaN gives 0. rad/s.
float ProportionalSpeed(float activation, float threshold, float max_velocity_rad_s) noexcept;

}  // namespace tentacle::control
