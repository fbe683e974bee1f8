// Safety gate.
#include "tentacle/actuation/command_gate.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tentacle::actuation {

const char* StopReasonName(StopReason reason) {
  switch (reason) {
    case StopReason::kNone:
      return "moving";
    case StopReason::kNoCommand:
      return "no command";
    case StopReason::kCommandStale:
      return "command stale";
    case StopReason::kControlLost:
      return "control lost";
    case StopReason::kMaxCoiling:
      return "maximum coiling";
    case StopReason::kFullExtension:
      return "full extension";
    case StopReason::kDisabled:
      return "disabled by control";
    case StopReason::kNotActive:
      return "not active";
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
  if (v > 0 && in.rotation_deg >= config_.max_coil_deg) return stop(StopReason::kMaxCoiling);
  if (v < 0 && in.rotation_deg <= config_.extension_tolerance_deg) {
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
