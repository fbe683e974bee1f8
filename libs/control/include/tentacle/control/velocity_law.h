// The velocity law of tentacle-control: calibrated activation(s) and the current motor rotation
// in, a signed velocity command out (paper: velocity mode, speed proportional to the activation
// above the 0.3 threshold), evaluated once per envelope sample.
//
// Two channels (e.g. biceps coils, triceps uncoils): each drives one direction; both above
// threshold (co-contraction) stops, and by default stays stopped until both have relaxed.
//
// One channel (the paper's biceps only): direction is a toggle the user flicks.
//   - A short contraction (a "flick": longer than toggle_burst_min_s, shorter than
//     toggle_burst_max_s) switches the direction; the tentacle does not move.
//   - A sustained contraction (held past toggle_burst_max_s) moves in the selected direction,
//     at the proportional speed, until released.
//   - At either end the direction is set to the only way the tentacle can go.
//
// Travel limits cap the result last (see travel_limits.h). Update() allocates nothing and reads
// no clock: time comes with each input.
#pragma once

#include <array>
#include <cstddef>
#include <string>

#include "tentacle/control/intention.h"
#include "tentacle/control/travel_limits.h"

namespace tentacle::control {

enum class Direction { kNone, kCoil, kUncoil };

enum class ChannelMode { kOneChannel, kTwoChannel };

/// Index into VelocityInput::activation: the only channel in one-channel mode, the coiling
/// muscle in two-channel mode.
inline constexpr std::size_t kCoilChannel = 0;
/// Index of the uncoiling muscle in two-channel mode (ignored in one-channel mode).
inline constexpr std::size_t kUncoilChannel = 1;

/// XM430-W210-R Velocity Limit(44) default: 330 units x 0.229 rpm = 75.6 rpm = 7.91 rad/s.
/// 7.9 rad/s stays at or under 330 units whether actuation rounds or truncates.
inline constexpr float kDefaultMaxVelocity_rad_s = 7.9f;

struct OneChannelConfig {
  /// Shorter contractions are ignored (spikes, twitches), s. [0, toggle_burst_max_s).
  double toggle_burst_min_s = 0.05;
  /// Contractions shorter than this switch direction; longer ones move once they pass it, s.
  /// It is also the delay before a sustained contraction starts moving. 0 disables switching by
  /// flicks (the direction then changes only at the ends).
  double toggle_burst_max_s = 0.3;
  /// At an end, select the only direction the tentacle can move in.
  bool reverse_at_limits = true;
};

struct TwoChannelConfig {
  /// After a co-contraction, stay stopped until both channels have released, so relaxing one
  /// muscle a little before the other does not jerk the tentacle.
  bool latch_co_contraction = true;
};

struct VelocityLawConfig {
  ChannelMode mode = ChannelMode::kOneChannel;
  /// Speed at activation 1, motor rad/s (> 0). Default from the servo's Velocity Limit.
  float max_velocity_rad_s = kDefaultMaxVelocity_rad_s;
  IntentionConfig intention;
  OneChannelConfig one_channel;
  TwoChannelConfig two_channel;
  TravelLimitsConfig limits;

  /// Why this config is unusable, naming the field ("intention.threshold ..."); empty when valid.
  std::string Validate() const;
};

struct VelocityInput {
  /// Monotonic time of this sample, s. Only differences matter.
  double time_s = 0.0;
  /// Calibrated activations in [0, 1] (see kCoilChannel, kUncoilChannel). NaN stops.
  std::array<float, 2> activation{};
  /// Motor rotation since the rest position (0 = fully extended), degrees. NaN stops.
  double rotation_deg = 0.0;
};

struct VelocityOutput {
  /// Signed motor velocity after the travel limits, rad/s: > 0 coils, < 0 uncoils, 0 stops.
  float velocity_rad_s = 0.0f;
  /// Direction the user asks for now (kNone: no movement asked, a flick in progress, or a
  /// co-contraction). At an end it stays set while velocity_rad_s is 0.
  Direction direction = Direction::kNone;
  /// One-channel: where a sustained contraction moves. Two-channel: equal to direction.
  Direction selected_direction = Direction::kNone;
  /// Activation of the driving channel (the larger one when none drives), [0, 1].
  float activation = 0.0f;
  /// A channel is above threshold (after hysteresis).
  bool intention = false;
  /// Two-channel: stopped by a co-contraction (both above threshold, or its latch).
  bool co_contraction = false;
  /// One-channel: the selected direction changed at this sample (a flick or an end).
  bool direction_switched = false;
  /// The travel limits made the speed smaller than the activation asked for.
  bool speed_limited = false;
  /// False when an activation or the rotation was NaN: the output is a stop.
  bool input_valid = true;
};

class VelocityLaw {
 public:
  /// Throws std::invalid_argument with config.Validate()'s reason.
  explicit VelocityLaw(const VelocityLawConfig& config = {});

  /// One control step. Allocates nothing.
  VelocityOutput Update(const VelocityInput& input) noexcept;

  /// Forgets intentions, flicks and latches; the one-channel direction returns to coil.
  void Reset() noexcept;

  const VelocityLawConfig& config() const noexcept { return config_; }

 private:
  enum class Burst { kIdle, kPending, kMoving };

  VelocityOutput UpdateOneChannel(const VelocityInput& input) noexcept;
  VelocityOutput UpdateTwoChannel(const VelocityInput& input) noexcept;
  float Speed(float activation) const noexcept;

  VelocityLawConfig config_;
  std::array<IntentionDetector, 2> detectors_;
  // One-channel state.
  Burst burst_ = Burst::kIdle;
  double burst_start_s_ = 0.0;
  Direction selected_ = Direction::kCoil;
  // Two-channel state.
  bool latched_ = false;
};

/// Name of a direction for logs and tests ("none", "coil", "uncoil").
const char* DirectionName(Direction direction) noexcept;

}  // namespace tentacle::control
