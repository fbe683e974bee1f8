// Safety gate.
#include "tentacle/actuation/command_gate.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tentacle::actuation {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

}  // namespace

const char* StopReasonName(StopReason reason) {
  switch (reason) {
    case StopReason::kNone: return "moving";
    case StopReason::kNoCommand: return "no command";
    case StopReason::kCommandStale: return "command stale";
    case StopReason::kControlLost: return "control lost";
    case StopReason::kMaxCoiling: return "maximum coiling";
    case StopReason::kFullExtension: return "full extension";
    case StopReason::kDisabled: return "disabled by control";
    case StopReason::kNotActive: return "not active";
  }
  return "?";
}

std::string GateConfig::Validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0; };
  if (!positive(command_timeout_s)) return "command_timeout_s must be positive";
  if (!positive(max_coil_deg)) return "max_coil_deg must be positive";
  if (!std::isfinite(extension_tolerance_deg) || extension_tolerance_deg < 0 ||
      extension_tolerance_deg >= max_coil_deg) {
    return "extension_tolerance_deg must be in [0, max_coil_deg)";
  }
  if (!positive(velocity_limit_rad_s)) return "velocity_limit_rad_s must be positive";
  if (std::abs(coil_servo_sign) != 1) return "coil_servo_sign must be +1 or -1";
  if (std::abs(release_servo_sign) != 1) return "release_servo_sign must be +1 or -1";
  if (!std::isfinite(deceleration_rad_s2) || deceleration_rad_s2 < 0) {
    return "deceleration_rad_s2 must be finite and >= 0";
  }
  return {};
}

CommandGate::CommandGate(GateConfig config) : config_(config) {
  const std::string problem = config_.Validate();
  if (!problem.empty()) throw std::invalid_argument(problem);
}

GateOutput CommandGate::Update(const GateInput& in) const noexcept {
  GateOutput out;
  auto stop = [&](StopReason reason) {
    out.reason = reason;
    return out;
  };
  if (!in.active) return stop(StopReason::kNotActive);
  if (in.command.received_s < 0) return stop(StopReason::kNoCommand);
  if (!in.control_alive) return stop(StopReason::kControlLost);
  if (!(in.now_s - in.command.received_s <= config_.command_timeout_s)) {
    return stop(StopReason::kCommandStale);
  }
  if (!in.command.enable) return stop(StopReason::kDisabled);
  double v = in.command.velocity_rad_s;
  if (!std::isfinite(v) || v == 0.0) return stop(StopReason::kNoCommand);
  if (!std::isfinite(in.rotation_deg)) return stop(StopReason::kNotActive);
  // Where the tentacle comes to rest if the goal went to zero now: the servos ramp down at
  // their deceleration from the present speed (an unknown speed counts as none).
  const double present = std::isfinite(in.present_velocity_rad_s) ? in.present_velocity_rad_s : 0.0;
  const double stopping_deg =
      config_.deceleration_rad_s2 > 0
          ? present * std::abs(present) / (2.0 * config_.deceleration_rad_s2) * kRadToDeg
          : 0.0;
  if (v > 0 && in.rotation_deg + std::max(stopping_deg, 0.0) >= config_.max_coil_deg) {
    return stop(StopReason::kMaxCoiling);
  }
  if (v < 0 && in.rotation_deg + std::min(stopping_deg, 0.0) <= config_.extension_tolerance_deg) {
    return stop(StopReason::kFullExtension);
  }
  v = std::clamp(v, -config_.velocity_limit_rad_s, config_.velocity_limit_rad_s);
  out.tentacle_velocity_rad_s = v;
  // One cable in, the other out by the same length: both servos turn at the same speed.
  out.servo_goal_rad_s = {config_.coil_servo_sign * v, config_.release_servo_sign * v};
  out.reason = StopReason::kNone;
  return out;
}

}  // namespace tentacle::actuation
