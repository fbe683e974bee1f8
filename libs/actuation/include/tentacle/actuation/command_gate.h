// The safety gate between tentacle-control's velocity command and the servos: the command goes
// to the bus only while it is fresh, control is alive, the lifecycle is ACTIVE and the tentacle
// is inside its travel; otherwise zero, with the reason. One cable reels in while the other pays
// out: the gate turns the tentacle velocity into both servos' goals. Pure, no clock reads.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace tentacle::actuation {

enum class StopReason : std::uint8_t {
  kNone = 0,
  kNoCommand,
  kCommandStale,
  kControlLost,
  kMaxCoiling,
  kFullExtension,
  kDisabled,
  kNotActive,
};
const char* StopReasonName(StopReason reason);

struct GateConfig {
  double command_timeout_s = 0.020;      ///< the velocity_command topic's deadline
  double max_coil_deg = 600.0;           ///< coiling stop (end of zone 3)
  double extension_tolerance_deg = 1.0;  ///< "fully extended" within this of 0
  double velocity_limit_rad_s = 7.9;
  /// Sign of the coiling servo's Goal Velocity that reels its cable in, and of the releasing
  /// servo's that pays its cable out, as mounted (mirror-image mounting: opposite signs).
  int coil_servo_sign = 1;
  int release_servo_sign = -1;

  /// Empty when valid, otherwise the offending field.
  std::string Validate() const;
};

struct Command {
  double velocity_rad_s = 0.0;  ///< > 0 coils
  bool enable = false;
  double received_s = -1.0;  ///< monotonic time it arrived; < 0: none yet
  std::int64_t origin_time_ns = 0;
};

struct GateInput {
  double now_s = 0.0;
  Command command;
  bool control_alive = false;
  bool active = false;        ///< lifecycle ACTIVE (torque on)
  double rotation_deg = 0.0;  ///< coiling rotation since rest
};

struct GateOutput {
  double tentacle_velocity_rad_s = 0.0;              ///< applied (after limits), > 0 coils
  std::array<double, 2> servo_goal_rad_s{0.0, 0.0};  ///< [coiling servo, releasing servo]
  StopReason reason = StopReason::kNoCommand;
};

class CommandGate {
 public:
  explicit CommandGate(GateConfig config);  ///< throws std::invalid_argument
  GateOutput Update(const GateInput& input) const noexcept;
  const GateConfig& config() const { return config_; }

 private:
  GateConfig config_;
};

}  // namespace tentacle::actuation
