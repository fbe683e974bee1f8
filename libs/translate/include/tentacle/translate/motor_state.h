// MotorState <-> actuation::MotorSample, the one plain form of a servo's state: actuation writes
// it, and every consumer (detection, haptics, control, session) takes the fields it needs from it.
// The lifecycle and the stop reason are the IDL's enums value for value (checked at compile time
// in motor_state.cc).
#pragma once

#include "actuationPubSubTypes.h"
#include "tentacle/actuation/actuator.h"

namespace tentacle::translate {

msg::StopReason ToMsg(actuation::StopReason reason);
/// A value beyond the IDL's (a newer actuation) reads as kNotActive: the motors are held.
actuation::StopReason FromMsg(msg::StopReason reason);
msg::ActuatorLifecycle ToMsg(actuation::Lifecycle lifecycle);
/// A value beyond the IDL's reads as kFault.
actuation::Lifecycle FromMsg(msg::ActuatorLifecycle lifecycle);

/// Fills every field of `out` but the header (the writer's); allocates nothing.
void ToMsg(const actuation::MotorSample& sample, msg::MotorState& out);
actuation::MotorSample FromMsg(const msg::MotorState& state);

}  // namespace tentacle::translate
