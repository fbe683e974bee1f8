// Threshold with release hysteresis, and the threshold-to-full-speed proportional map.
#include "tentacle/control/intention.h"

#include <cmath>
#include <stdexcept>

#include "tentacle/config/text_config.h"

namespace tentacle::control {
std::string IntentionConfig::Validate() const {
  if (!(threshold > 0.0f && threshold < 1.0f)) {
    return "threshold must be in (0, 1), got " +
           config::FormatValue(static_cast<double>(threshold));
  }
  if (!(hysteresis >= 0.0f && hysteresis < threshold)) {
    return "hysteresis must be in [0, threshold " +
           config::FormatValue(static_cast<double>(threshold)) + "), got " +
           config::FormatValue(static_cast<double>(hysteresis));
  }
  return {};
}

IntentionDetector::IntentionDetector(const IntentionConfig& config) : config_(config) {
  const std::string problem = config_.Validate();
  if (!problem.empty()) throw std::invalid_argument("intention: " + problem);
}

bool IntentionDetector::Update(float activation) noexcept {
  // Comparisons are written so that NaN is "below" both levels.
  if (active_) {
    active_ = activation >= config_.threshold - config_.hysteresis;
  } else {
    active_ = activation >= config_.threshold;
  }
  return active_;
}

float ProportionalSpeed(float activation, float threshold, float max_velocity_rad_s) noexcept {
  if (!(activation > threshold)) return 0.0f;
  const float fraction = (activation - threshold) / (1.0f - threshold);
  return max_velocity_rad_s * std::fmin(fraction, 1.0f);
}

}  // namespace tentacle::control
