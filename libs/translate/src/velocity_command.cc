// VelocityCommand translator (velocity_command.h).
#include "tentacle/translate/velocity_command.h"

namespace tentacle::translate {

msg::Direction ToMsg(control::Direction direction) {
  switch (direction) {
    case control::Direction::kCoil:
      return msg::DIRECTION_COIL;
    case control::Direction::kUncoil:
      return msg::DIRECTION_UNCOIL;
    case control::Direction::kNone:
      break;
  }
  return msg::DIRECTION_NONE;
}

control::Direction FromMsg(msg::Direction direction) {
  switch (direction) {
    case msg::DIRECTION_COIL:
      return control::Direction::kCoil;
    case msg::DIRECTION_UNCOIL:
      return control::Direction::kUncoil;
    default:
      return control::Direction::kNone;
  }
}

void ToMsg(const VelocityCommand& c, msg::VelocityCommand& out) {
  out.direction(ToMsg(c.direction));
  out.velocity_rad_s(static_cast<float>(c.velocity_rad_s));
  out.activation(static_cast<float>(c.activation));
  out.enable(c.enable);
}

VelocityCommand FromMsg(const msg::VelocityCommand& c) {
  VelocityCommand out;
  out.direction = FromMsg(c.direction());
  out.velocity_rad_s = c.velocity_rad_s();
  out.activation = c.activation();
  out.enable = c.enable();
  return out;
}

actuation::Command ToGateCommand(const msg::VelocityCommand& command, double received_s) {
  const VelocityCommand c = FromMsg(command);
  actuation::Command out;
  out.velocity_rad_s = c.velocity_rad_s;
  out.enable = c.enable;
  out.received_s = received_s;
  out.origin_time_ns = command.header().origin_time_ns();
  return out;
}

}  // namespace tentacle::translate
