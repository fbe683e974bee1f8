// MotorState translator (motor_state.h).
#include "tentacle/translate/motor_state.h"

namespace tentacle::translate {
namespace {

using actuation::Lifecycle;
using actuation::StopReason;

// The plain enums are the IDL's, value for value, so the casts below are exact.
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

msg::StopReason ToMsg(StopReason reason) { return static_cast<msg::StopReason>(reason); }

StopReason FromMsg(msg::StopReason reason) {
  if (static_cast<unsigned>(reason) > static_cast<unsigned>(msg::STOP_NOT_ACTIVE)) {
    return StopReason::kNotActive;
  }
  return static_cast<StopReason>(reason);
}

msg::ActuatorLifecycle ToMsg(Lifecycle lifecycle) {
  return static_cast<msg::ActuatorLifecycle>(lifecycle);
}

Lifecycle FromMsg(msg::ActuatorLifecycle lifecycle) {
  if (static_cast<unsigned>(lifecycle) > static_cast<unsigned>(msg::ACTUATOR_FAULT)) {
    return Lifecycle::kFault;
  }
  return static_cast<Lifecycle>(lifecycle);
}

void ToMsg(const actuation::MotorSample& s, msg::MotorState& out) {
  out.motor_id(s.motor_id);
  out.lifecycle(ToMsg(s.lifecycle));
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
  out.stop_reason(ToMsg(s.stop_reason));
}

actuation::MotorSample FromMsg(const msg::MotorState& m) {
  actuation::MotorSample s;
  s.motor_id = m.motor_id();
  s.lifecycle = FromMsg(m.lifecycle());
  s.torque_enabled = m.torque_enabled();
  s.position_rad = m.position_rad();
  s.velocity_rad_s = m.velocity_rad_s();
  s.goal_velocity_rad_s = m.goal_velocity_rad_s();
  s.current_ma = m.current_ma();
  s.hardware_error = m.hardware_error();
  s.input_voltage_v = m.input_voltage_v();
  s.temperature_c = m.temperature_c();
  s.bus_time_ns = m.bus_time_ns();
  s.goal_write_time_ns = m.goal_write_time_ns();
  s.rotation_deg = m.rotation_deg();
  s.stop_reason = FromMsg(m.stop_reason());
  return s;
}

}  // namespace tentacle::translate
