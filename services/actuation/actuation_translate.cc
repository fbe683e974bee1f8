// Velocity command and motor state translators.
#include "actuation_translate.h"

namespace tentacle::actuation {
namespace {

// The plain enums are the IDL's, value for value (MotorState carries them as numbers).
static_assert(static_cast<int>(Lifecycle::kUnconfigured) == msg::ACTUATOR_UNCONFIGURED);
static_assert(static_cast<int>(Lifecycle::kInactive) == msg::ACTUATOR_INACTIVE);
static_assert(static_cast<int>(Lifecycle::kActive) == msg::ACTUATOR_ACTIVE);
static_assert(static_cast<int>(Lifecycle::kFault) == msg::ACTUATOR_FAULT);
static_assert(static_cast<int>(StopReason::kNone) == msg::STOP_NONE);
static_assert(static_cast<int>(StopReason::kNoCommand) == msg::STOP_NO_COMMAND);
static_assert(static_cast<int>(StopReason::kCommandStale) == msg::STOP_COMMAND_STALE);
static_assert(static_cast<int>(StopReason::kControlLost) == msg::STOP_CONTROL_LOST);
static_assert(static_cast<int>(StopReason::kMaxCoiling) == msg::STOP_MAX_COILING);
static_assert(static_cast<int>(StopReason::kFullExtension) == msg::STOP_FULL_EXTENSION);
static_assert(static_cast<int>(StopReason::kDisabled) == msg::STOP_DISABLED);
static_assert(static_cast<int>(StopReason::kNotActive) == msg::STOP_NOT_ACTIVE);

}  // namespace

Command FromVelocityCommandMsg(const msg::VelocityCommand& command, double received_s) {
  Command out;
  out.velocity_rad_s = command.velocity_rad_s();
  out.enable = command.enable();
  out.received_s = received_s;
  out.origin_time_ns = command.header().origin_time_ns();
  return out;
}

void ToMotorStateMsg(const MotorSample& s, msg::MotorState& out) {
  out.motor_id(s.motor_id);
  out.lifecycle(static_cast<msg::ActuatorLifecycle>(s.lifecycle));
  out.torque_enabled(s.torque_enabled);
  out.position_rad(s.position_rad);
  out.velocity_rad_s(static_cast<float>(s.velocity_rad_s));
  out.goal_velocity_rad_s(static_cast<float>(s.goal_velocity_rad_s));
  out.current_ma(static_cast<float>(s.current_ma));
  out.hardware_error(s.hardware_error);
  out.input_voltage_v(static_cast<float>(s.input_voltage_v));
  out.temperature_c(static_cast<float>(s.temperature_c));
  out.bus_time_ns(s.bus_time_ns);
  out.goal_write_time_ns(s.goal_write_time_ns);
  out.rotation_deg(static_cast<float>(s.rotation_deg));
  out.stop_reason(static_cast<std::uint8_t>(s.stop_reason));
}

}  // namespace tentacle::actuation
