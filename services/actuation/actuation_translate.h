// tentacle-actuation's edge: the velocity command and the motor state, IDL type <-> the plain
// structs of libs/actuation, one function per message and direction.
#pragma once

#include "actuationPubSubTypes.h"
#include "controlPubSubTypes.h"
#include "tentacle/actuation/actuator.h"

namespace tentacle::actuation {

/// The command as the gate takes it; `received_s`: CLOCK_MONOTONIC when it arrived, s.
Command FromVelocityCommandMsg(const msg::VelocityCommand& command, double received_s);
/// Fills every field of `out` but the header (the writer's).
void ToMotorStateMsg(const MotorSample& sample, msg::MotorState& out);

}  // namespace tentacle::actuation
