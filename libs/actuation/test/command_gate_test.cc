// The safety gate: every reason to stop, the travel limits, and the mirrored servo goals.
#include <gtest/gtest.h>

#include <cmath>

#include "tentacle/actuation/command_gate.h"

namespace tentacle::actuation {
namespace {

GateInput Moving(double velocity) {
  GateInput in;
  in.now_s = 10.0;
  in.command.velocity_rad_s = velocity;
  in.command.enable = true;
  in.command.received_s = 9.995;
  in.control_alive = true;
  in.active = true;
  in.rotation_deg = 300.0;
  return in;
}

TEST(CommandGate, PassesAFreshCommandToBothServosMirrored) {
  CommandGate gate(GateConfig{});
  GateOutput out = gate.Update(Moving(2.0));
  EXPECT_EQ(out.reason, StopReason::kNone);
  EXPECT_DOUBLE_EQ(out.servo_goal_rad_s[0], 2.0);
  EXPECT_DOUBLE_EQ(out.servo_goal_rad_s[1], -2.0);
  out = gate.Update(Moving(-1.5));
  EXPECT_DOUBLE_EQ(out.servo_goal_rad_s[0], -1.5);
  EXPECT_DOUBLE_EQ(out.servo_goal_rad_s[1], 1.5);
  // Clamped to the velocity limit.
  out = gate.Update(Moving(50.0));
  EXPECT_DOUBLE_EQ(out.tentacle_velocity_rad_s, 7.9);
}

TEST(CommandGate, EveryStopReason) {
  CommandGate gate(GateConfig{});
  GateInput in = Moving(2.0);
  in.active = false;
  EXPECT_EQ(gate.Update(in).reason, StopReason::kNotActive);
  in = Moving(2.0);
  in.command.received_s = -1;
  EXPECT_EQ(gate.Update(in).reason, StopReason::kNoCommand);
  in = Moving(2.0);
  in.control_alive = false;
  EXPECT_EQ(gate.Update(in).reason, StopReason::kControlLost);
  in = Moving(2.0);
  in.now_s = in.command.received_s + 0.021;  // past the 20 ms deadline
  EXPECT_EQ(gate.Update(in).reason, StopReason::kCommandStale);
  in = Moving(2.0);
  in.command.enable = false;
  EXPECT_EQ(gate.Update(in).reason, StopReason::kDisabled);
  in = Moving(std::nan(""));
  EXPECT_EQ(gate.Update(in).reason, StopReason::kNoCommand);
  in = Moving(2.0);
  in.rotation_deg = 600.0;
  EXPECT_EQ(gate.Update(in).reason, StopReason::kMaxCoiling);
  in.command.velocity_rad_s = -2.0;  // uncoiling from the stop is allowed
  EXPECT_EQ(gate.Update(in).reason, StopReason::kNone);
  in = Moving(-2.0);
  in.rotation_deg = 0.5;
  EXPECT_EQ(gate.Update(in).reason, StopReason::kFullExtension);
  in.command.velocity_rad_s = 2.0;  // coiling from rest is allowed
  EXPECT_EQ(gate.Update(in).reason, StopReason::kNone);
  for (StopReason r : {StopReason::kNotActive, StopReason::kControlLost}) {
    EXPECT_STRNE(StopReasonName(r), "?");
  }
}

TEST(CommandGate, StoppedOutputsAreZero) {
  CommandGate gate(GateConfig{});
  GateInput in = Moving(3.0);
  in.control_alive = false;
  GateOutput out = gate.Update(in);
  EXPECT_EQ(out.servo_goal_rad_s[0], 0.0);
  EXPECT_EQ(out.servo_goal_rad_s[1], 0.0);
  EXPECT_EQ(out.tentacle_velocity_rad_s, 0.0);
}

TEST(CommandGate, BadConfigNamesTheField) {
  GateConfig config;
  config.command_timeout_s = 0;
  EXPECT_EQ(config.Validate().rfind("command_timeout_s", 0), 0u);
  config = {};
  config.coil_servo_sign = 2;
  EXPECT_EQ(config.Validate().rfind("coil_servo_sign", 0), 0u);
  config = {};
  config.velocity_limit_rad_s = std::nan("");
  EXPECT_THROW(CommandGate gate(config), std::invalid_argument);
}

}  // namespace
}  // namespace tentacle::actuation
