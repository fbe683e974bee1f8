// One- and two-channel direction logic around the proportional law and the travel limits.
#include "tentacle/control/velocity_law.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "tentacle/config/text_config.h"

namespace tentacle::control {
namespace {

Direction Opposite(Direction direction) {
  return direction == Direction::kCoil ? Direction::kUncoil : Direction::kCoil;
}

float Sign(Direction direction) {
  if (direction == Direction::kCoil) return 1.0f;
  if (direction == Direction::kUncoil) return -1.0f;
  return 0.0f;
}

const VelocityLawConfig& Validated(const VelocityLawConfig& config) {
  const std::string problem = config.Validate();
  if (!problem.empty()) throw std::invalid_argument("velocity law: " + problem);
  return config;
}

// NaN-free maximum for the reported activation.
float Larger(float a, float b) { return std::fmax(std::fmax(a, 0.0f), std::fmax(b, 0.0f)); }

}  // namespace

std::string VelocityLawConfig::Validate() const {
  if (!(std::isfinite(max_velocity_rad_s) && max_velocity_rad_s > 0.0f)) {
    return "max_velocity_rad_s must be > 0, got " +
           config::FormatValue(static_cast<double>(max_velocity_rad_s));
  }
  std::string problem = intention.Validate();
  if (!problem.empty()) return "intention." + problem;
  const double burst_max_s = one_channel.toggle_burst_max_s;
  if (!(std::isfinite(burst_max_s) && burst_max_s >= 0.0)) {
    return "one_channel.toggle_burst_max_s must be >= 0, got " + config::FormatValue(burst_max_s);
  }
  const double burst_min_s = one_channel.toggle_burst_min_s;
  if (!(burst_min_s >= 0.0 && (burst_min_s < burst_max_s || burst_max_s == 0.0))) {
    return "one_channel.toggle_burst_min_s must be in [0, toggle_burst_max_s " +
           config::FormatValue(burst_max_s) + "), got " + config::FormatValue(burst_min_s);
  }
  problem = limits.Validate();
  if (!problem.empty()) return "limits." + problem;
  return {};
}

VelocityLaw::VelocityLaw(const VelocityLawConfig& config)
    : config_(Validated(config)),
      detectors_{IntentionDetector(config_.intention), IntentionDetector(config_.intention)} {}

void VelocityLaw::Reset() noexcept {
  for (IntentionDetector& detector : detectors_) detector.Reset();
  burst_ = Burst::kIdle;
  burst_start_s_ = 0.0;
  selected_ = Direction::kCoil;
  latched_ = false;
}

float VelocityLaw::Speed(float activation) const noexcept {
  return ProportionalSpeed(activation, config_.intention.threshold, config_.max_velocity_rad_s);
}

VelocityOutput VelocityLaw::Update(const VelocityInput& input) noexcept {
  VelocityOutput output =
      config_.mode == ChannelMode::kOneChannel ? UpdateOneChannel(input) : UpdateTwoChannel(input);
  if (!std::isfinite(input.rotation_deg)) output.input_valid = false;
  const float requested_rad_s = output.velocity_rad_s;
  output.velocity_rad_s =
      LimitVelocity(requested_rad_s, input.rotation_deg, config_.max_velocity_rad_s, config_.limits,
                    &output.speed_limited);
  return output;
}

VelocityOutput VelocityLaw::UpdateOneChannel(const VelocityInput& input) noexcept {
  VelocityOutput output;
  const float activation = input.activation[kCoilChannel];
  const double now_s = input.time_s;
  IntentionDetector& detector = detectors_[kCoilChannel];
  if (std::isnan(activation)) {
    // A broken signal is not a flick: drop the contraction in progress without switching.
    detector.Reset();
    burst_ = Burst::kIdle;
    output.input_valid = false;
    output.selected_direction = selected_;
    return output;
  }
  output.activation = std::fmax(activation, 0.0f);
  const bool active = detector.Update(activation);
  output.intention = active;
  const double burst_max_s = config_.one_channel.toggle_burst_max_s;

  if (active && burst_ == Burst::kIdle) {
    burst_ = burst_max_s > 0.0 ? Burst::kPending : Burst::kMoving;
    burst_start_s_ = now_s;
  }
  if (burst_ == Burst::kPending && active && now_s - burst_start_s_ >= burst_max_s) {
    burst_ = Burst::kMoving;
  }
  if (!active && burst_ != Burst::kIdle) {
    const double duration_s = now_s - burst_start_s_;
    if (burst_ == Burst::kPending && duration_s >= config_.one_channel.toggle_burst_min_s) {
      selected_ = Opposite(selected_);
      output.direction_switched = true;
    }
    burst_ = Burst::kIdle;
  }
  // At an end, the only feasible direction is selected, but never in the middle of a
  // contraction: a held coil must not turn into an uncoil by itself.
  if (burst_ == Burst::kIdle && config_.one_channel.reverse_at_limits &&
      std::isfinite(input.rotation_deg)) {
    const TravelLimitsConfig& limits = config_.limits;
    const bool at_coiled_end =
        input.rotation_deg >= limits.max_coil_rotation_deg - limits.at_limit_tolerance_deg;
    const bool at_extended_end =
        input.rotation_deg <= limits.extended_rotation_deg + limits.at_limit_tolerance_deg;
    if ((selected_ == Direction::kCoil && at_coiled_end) ||
        (selected_ == Direction::kUncoil && at_extended_end)) {
      selected_ = Opposite(selected_);
      output.direction_switched = true;
    }
  }
  output.selected_direction = selected_;
  if (burst_ == Burst::kMoving) {
    output.direction = selected_;
    output.velocity_rad_s = Sign(selected_) * Speed(activation);
  }
  return output;
}

VelocityOutput VelocityLaw::UpdateTwoChannel(const VelocityInput& input) noexcept {
  VelocityOutput output;
  const float coil = input.activation[kCoilChannel];
  const float uncoil = input.activation[kUncoilChannel];
  if (std::isnan(coil) || std::isnan(uncoil)) {
    for (IntentionDetector& detector : detectors_) detector.Reset();
    latched_ = false;
    output.input_valid = false;
    return output;
  }
  const bool coil_active = detectors_[kCoilChannel].Update(coil);
  const bool uncoil_active = detectors_[kUncoilChannel].Update(uncoil);
  output.intention = coil_active || uncoil_active;
  output.activation = Larger(coil, uncoil);
  if (coil_active && uncoil_active) {
    latched_ = config_.two_channel.latch_co_contraction;
    output.co_contraction = true;
    return output;
  }
  if (latched_) {
    if (!output.intention) latched_ = false;  // both relaxed: the latch is released
    output.co_contraction = latched_;
    if (latched_) return output;
  }
  if (coil_active) {
    output.direction = Direction::kCoil;
    output.activation = coil;
    output.velocity_rad_s = Speed(coil);
  } else if (uncoil_active) {
    output.direction = Direction::kUncoil;
    output.activation = uncoil;
    output.velocity_rad_s = -Speed(uncoil);
  }
  output.selected_direction = output.direction;
  return output;
}

const char* DirectionName(Direction direction) noexcept {
  switch (direction) {
    case Direction::kCoil:
      return "coil";
    case Direction::kUncoil:
      return "uncoil";
    case Direction::kNone:
      break;
  }
  return "none";
}

}  // namespace tentacle::control
