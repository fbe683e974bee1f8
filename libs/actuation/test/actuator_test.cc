// The Actuator against a scripted servo pair and clock: every safety rule of tentacle-actuation
// (stale command, lost control, both travel stops, the fault rule, the watchdog re-arm, the
// multi-turn restore after a reboot, the rest frame, activation retries, reconnection) without a
// process, a bus or a network. The bus runs at 500 Hz (a 2 ms slot); the command times out
// after 20 ms.
#include "tentacle/actuation/actuator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "mock_servo_pair.h"

namespace tentacle::actuation {
namespace {

using testing::MockServoPair;
using testing::ScriptedClock;

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr std::int64_t kMs = 1'000'000;

class ActuatorTest : public ::testing::Test {
 protected:
  ActuatorTest() {
    config_.gate.command_timeout_s = 0.020;
    input_.control_alive = true;
  }

  void Make() { actuator_ = std::make_unique<Actuator>(config_, servos_, clock_); }

  // Control's command, arriving now; its EMG sample was taken 1 ms before.
  void Command(double velocity_rad_s, bool enable = true) {
    input_.command.velocity_rad_s = velocity_rad_s;
    input_.command.enable = enable;
    input_.command.received_s = clock_.MonotonicS();
    input_.command.origin_time_ns = clock_.RealtimeNs() - kMs;
    ++input_.command_count;
  }

  // The clock moves on to the step the actuator asked for; one step.
  const StepOutput& Slot() {
    clock_.AdvanceTo(next_ns_);
    const StepOutput& out = actuator_->Step(input_);
    next_ns_ = out.next_step_ns;
    return out;
  }
  // A fresh command at the slot, then the slot.
  const StepOutput& Move(double velocity_rad_s) {
    clock_.AdvanceTo(next_ns_);
    Command(velocity_rad_s);
    return Slot();
  }
  // Moves the coiling cable in by `deg` (the releasing servo turns the other way).
  void Coil(double deg) {
    servos_.position_rad[0] += deg * kDegToRad;
    servos_.position_rad[1] -= deg * kDegToRad;
  }
  bool Moving() const { return servos_.goal_rad_s[0] != 0.0 || servos_.goal_rad_s[1] != 0.0; }

  ActuatorConfig config_;
  ScriptedClock clock_;
  MockServoPair servos_{clock_};
  std::unique_ptr<Actuator> actuator_;
  ActuatorInput input_;
  std::int64_t next_ns_ = 0;
};

TEST_F(ActuatorTest, ConfiguresActivatesAndFollowsAFreshCommandMirrored) {
  Make();
  const StepOutput& out = Move(2.0);
  EXPECT_EQ(actuator_->lifecycle(), Lifecycle::kActive);
  EXPECT_TRUE(servos_.torque());
  ASSERT_TRUE(out.publish);
  // At rest (the first reading) coiling goes through.
  EXPECT_EQ(out.samples[0].stop_reason, StopReason::kNone);
  EXPECT_DOUBLE_EQ(out.samples[0].goal_velocity_rad_s, 2.0);
  EXPECT_DOUBLE_EQ(out.samples[1].goal_velocity_rad_s, -2.0);
  EXPECT_EQ(out.samples[0].lifecycle, Lifecycle::kActive);
  EXPECT_TRUE(out.samples[1].torque_enabled);
  EXPECT_EQ(servos_.goal_rad_s, (std::array<double, 2>{2.0, -2.0}));
  EXPECT_EQ(out.samples[0].motor_id, 1);
  EXPECT_EQ(out.samples[1].motor_id, 2);
  // The next full cycle is one period after this one began.
  EXPECT_EQ(out.next_step_ns, clock_.mono_ns - servos_.exchange_ns + 2 * kMs);
  EXPECT_TRUE(out.wake_on_command);
}

TEST_F(ActuatorTest, RestIsTheFirstReadingAndBothServosReportTheSameRotation) {
  Make();
  StepOutput out = Slot();
  EXPECT_DOUBLE_EQ(out.samples[0].position_rad, 0.0);
  EXPECT_DOUBLE_EQ(out.samples[1].position_rad, 0.0);
  Coil(90.0);
  out = Slot();
  EXPECT_NEAR(out.samples[0].position_rad, 90.0 * kDegToRad, 1e-9);
  EXPECT_NEAR(out.samples[1].position_rad, -90.0 * kDegToRad, 1e-9);
  EXPECT_NEAR(out.samples[0].rotation_deg, 90.0, 1e-9);
  EXPECT_NEAR(out.samples[1].rotation_deg, 90.0, 1e-9);
  // A reconnection without a reboot keeps the rest: the servos' multi-turn position survived.
  servos_.fail_kind = ServoError::Kind::kDeviceLost;
  servos_.failing_exchanges = 1;
  Slot();
  ASSERT_EQ(actuator_->lifecycle(), Lifecycle::kFault);
  out = Slot();
  ASSERT_EQ(actuator_->lifecycle(), Lifecycle::kActive);
  EXPECT_NEAR(out.samples[0].rotation_deg, 90.0, 1e-9);
  EXPECT_NEAR(out.samples[1].position_rad, -90.0 * kDegToRad, 1e-9);
}

TEST_F(ActuatorTest, NoCommandYetHoldsTheMotors) {
  Make();
  const StepOutput& out = Slot();
  EXPECT_EQ(actuator_->lifecycle(), Lifecycle::kActive);
  EXPECT_EQ(out.samples[0].stop_reason, StopReason::kNoCommand);
  ASSERT_FALSE(servos_.writes.empty());
  EXPECT_EQ(servos_.writes.back(), (std::array<double, 2>{0.0, 0.0}));
}

TEST_F(ActuatorTest, AStaleCommandStopsTheMotorsAfterTheCommandTimeout) {
  Make();
  Slot();
  Coil(300.0);
  Slot();
  Command(2.0);
  const double received_s = clock_.MonotonicS();
  bool stopped = false;
  while (clock_.MonotonicS() - received_s < 0.030) {
    const StepOutput& out = Slot();
    const double age_s = clock_.MonotonicS() - received_s;
    if (age_s < 0.019) {
      EXPECT_TRUE(Moving()) << "stopped " << age_s * 1e3 << " ms after the command";
      EXPECT_EQ(out.samples[0].stop_reason, StopReason::kNone);
    } else if (age_s > 0.0205) {
      EXPECT_FALSE(Moving()) << "still moving " << age_s * 1e3 << " ms after the command";
      EXPECT_EQ(out.samples[0].stop_reason, StopReason::kCommandStale);
      EXPECT_DOUBLE_EQ(out.samples[0].goal_velocity_rad_s, 0.0);
      stopped = true;
    }
  }
  EXPECT_TRUE(stopped);
}

TEST_F(ActuatorTest, LostControlStopsTheMotorsAtOnce) {
  Make();
  Slot();
  Coil(300.0);
  Move(2.0);
  ASSERT_TRUE(Moving());
  input_.control_alive = false;  // the writer is gone; its last command is still fresh
  const StepOutput& out = Slot();
  EXPECT_FALSE(Moving());
  EXPECT_EQ(out.samples[0].stop_reason, StopReason::kControlLost);
  // Also a fresh command from a process that is no longer alive does not move them.
  Move(2.0);
  EXPECT_FALSE(Moving());
}

TEST_F(ActuatorTest, CoilingStopsAtMaximumCoilingUncoilingStillWorks) {
  config_.gate.max_coil_deg = 600.0;
  Make();
  Slot();
  Coil(599.0);
  Move(2.0);
  EXPECT_TRUE(Moving()) << "stopped before the coiling stop";
  Coil(1.5);  // 600.5 deg
  Move(2.0);  // the reading that reaches the stop
  const StepOutput& out = Move(2.0);
  EXPECT_FALSE(Moving());
  EXPECT_EQ(out.samples[0].stop_reason, StopReason::kMaxCoiling);
  Move(-2.0);
  EXPECT_EQ(servos_.goal_rad_s, (std::array<double, 2>{-2.0, 2.0}));
}

TEST_F(ActuatorTest, UncoilingStopsAtFullExtensionCoilingStillWorks) {
  Make();
  Slot();  // rest: fully extended
  const StepOutput& out = Move(-2.0);
  EXPECT_FALSE(Moving());
  EXPECT_EQ(out.samples[0].stop_reason, StopReason::kFullExtension);
  Coil(5.0);
  Slot();  // reads 5 deg
  Move(-2.0);
  EXPECT_TRUE(Moving()) << "refused to uncoil 5 deg from the extension stop";
  Coil(-4.5);  // 0.5 deg: within the 1 deg tolerance
  Move(-2.0);
  Move(-2.0);
  EXPECT_FALSE(Moving());
  Move(2.0);
  EXPECT_TRUE(Moving());
}

TEST_F(ActuatorTest, BusErrorsAreAFaultOnlyOnceTheyLastBusFaultAfterMs) {
  config_.bus_fault_after_ms = 50.0;
  config_.max_consecutive_bus_errors = 5;
  Make();
  Slot();
  Coil(300.0);
  Move(1.0);
  servos_.failing_exchanges = -1;  // every read times out from now (3 ms each)
  clock_.AdvanceTo(next_ns_);
  const std::int64_t first_ns = clock_.mono_ns;
  int errors = 0;
  while (actuator_->lifecycle() == Lifecycle::kActive && errors < 100) {
    EXPECT_TRUE(servos_.torque());
    Move(1.0);
    ++errors;
  }
  ASSERT_EQ(actuator_->lifecycle(), Lifecycle::kFault);
  const double failing_ms = static_cast<double>(clock_.mono_ns - first_ns) / 1e6;
  EXPECT_GE(failing_ms, 50.0) << "a FAULT after " << errors << " errors in " << failing_ms << " ms";
  EXPECT_LT(failing_ms, 50.0 + 2 * 3.0) << "no FAULT when the errors lasted long enough";
  EXPECT_GT(errors, 5);
  EXPECT_FALSE(servos_.torque());
  EXPECT_EQ(servos_.state, MockServoPair::State::kUnconfigured);  // the bus closed
}

TEST_F(ActuatorTest, ErrorsThatStopEarlierAreNoFaultAndStartAgainFromZero) {
  Make();
  Slot();
  Coil(300.0);
  Move(1.0);
  for (int run = 0; run < 3; ++run) {
    servos_.failing_exchanges = 10;  // 10 errors (more than 5) over 30 ms (less than 50)
    for (int i = 0; i < 10; ++i) {
      Move(1.0);
      ASSERT_EQ(actuator_->lifecycle(), Lifecycle::kActive) << "run " << run << ", error " << i;
    }
    const StepOutput& out = Move(1.0);
    EXPECT_TRUE(out.publish);
    EXPECT_EQ(out.samples[0].stop_reason, StopReason::kNone);
    EXPECT_TRUE(Moving());
  }
  EXPECT_EQ(servos_.configures, 1);
}

TEST_F(ActuatorTest, ManyErrorsNeedMaxConsecutiveBusErrorsEvenWhenLong) {
  config_.bus_fault_after_ms = 0.0;
  config_.max_consecutive_bus_errors = 5;
  servos_.timeout_ns = 40 * kMs;
  Make();
  Move(1.0);
  servos_.failing_exchanges = -1;
  for (int i = 0; i < 4; ++i) {
    Move(1.0);
    EXPECT_EQ(actuator_->lifecycle(), Lifecycle::kActive) << "FAULT after " << i + 1 << " errors";
  }
  Move(1.0);
  EXPECT_EQ(actuator_->lifecycle(), Lifecycle::kFault);
}

TEST_F(ActuatorTest, ALostDeviceIsAFaultAtOnce) {
  Make();
  Move(1.0);
  servos_.fail_kind = ServoError::Kind::kDeviceLost;
  servos_.failing_exchanges = 1;
  const StepOutput& out = Move(1.0);
  EXPECT_EQ(actuator_->lifecycle(), Lifecycle::kFault);
  ASSERT_TRUE(out.publish);
  EXPECT_EQ(out.samples[0].lifecycle, Lifecycle::kFault);
  EXPECT_FALSE(out.samples[0].torque_enabled);
  EXPECT_EQ(out.samples[0].stop_reason, StopReason::kNotActive);
  EXPECT_EQ(servos_.deactivations, 1);
}

TEST_F(ActuatorTest, AFailedConfigurationWaitsTheReconnectPeriod) {
  config_.reconnect_period_s = 2.0;
  servos_.configure_failures = 2;
  Make();
  for (int attempt = 1; attempt <= 2; ++attempt) {
    clock_.AdvanceTo(next_ns_);
    const std::int64_t now = clock_.mono_ns;
    const StepOutput& out = Slot();
    EXPECT_EQ(actuator_->lifecycle(), Lifecycle::kUnconfigured);
    EXPECT_EQ(out.next_step_ns, now + 2'000 * kMs);
    EXPECT_FALSE(out.wake_on_command) << "a command would end the reconnect wait";
    ASSERT_TRUE(out.publish);
    EXPECT_EQ(out.samples[0].lifecycle, Lifecycle::kUnconfigured);
    EXPECT_EQ(out.samples[1].stop_reason, StopReason::kNotActive);
  }
  Slot();
  EXPECT_EQ(actuator_->lifecycle(), Lifecycle::kActive);
  EXPECT_EQ(servos_.configures, 3);
}

TEST_F(ActuatorTest, ReconnectionAfterAFaultWaitsForAFreshCommandBeforeMoving) {
  Make();
  Slot();
  Coil(300.0);
  Move(1.0);
  ASSERT_TRUE(Moving());
  servos_.fail_kind = ServoError::Kind::kDeviceLost;
  servos_.failing_exchanges = 1;
  servos_.configure_failures = 1;  // still gone at the first retry
  Move(1.0);
  ASSERT_EQ(actuator_->lifecycle(), Lifecycle::kFault);
  const StepOutput& retry = Slot();
  EXPECT_EQ(actuator_->lifecycle(), Lifecycle::kFault);
  EXPECT_FALSE(retry.wake_on_command);
  // Back after the reconnect period, with the command from before the fault still the newest.
  const std::size_t writes_before = servos_.writes.size();
  StepOutput out = Slot();
  ASSERT_EQ(actuator_->lifecycle(), Lifecycle::kActive);
  EXPECT_EQ(out.samples[0].stop_reason, StopReason::kCommandStale);
  for (std::size_t i = writes_before; i < servos_.writes.size(); ++i) {
    EXPECT_EQ(servos_.writes[i], (std::array<double, 2>{0.0, 0.0})) << "moved on an old command";
  }
  out = Slot();
  EXPECT_FALSE(Moving());
  out = Move(1.0);
  EXPECT_TRUE(Moving());
  EXPECT_EQ(out.samples[0].stop_reason, StopReason::kNone);
}

TEST_F(ActuatorTest, ActivationIsRetriedOnTimeouts) {
  config_.max_consecutive_bus_errors = 5;
  servos_.activate_errors = {ServoError::Kind::kTimeout, ServoError::Kind::kTimeout,
                             ServoError::Kind::kTimeout, ServoError::Kind::kTimeout};
  Make();
  Slot();
  EXPECT_EQ(actuator_->lifecycle(), Lifecycle::kActive);
  EXPECT_EQ(servos_.activations, 5);
}

TEST_F(ActuatorTest, ActivationFaultsAfterMaxAttemptsAndReconfiguresAtOnce) {
  config_.max_consecutive_bus_errors = 3;
  servos_.activate_errors.assign(3, ServoError::Kind::kTimeout);
  Make();
  const std::int64_t now = clock_.mono_ns;
  const StepOutput& out = Slot();
  EXPECT_EQ(actuator_->lifecycle(), Lifecycle::kFault);
  EXPECT_EQ(servos_.activations, 3);
  EXPECT_FALSE(servos_.torque());
  EXPECT_EQ(out.next_step_ns, now);  // the bus is closed: configure again without waiting
  Slot();
  EXPECT_EQ(actuator_->lifecycle(), Lifecycle::kActive);
}

TEST_F(ActuatorTest, ActivationFaultsAtOnceOnAnErrorOtherThanATimeout) {
  servos_.activate_errors = {ServoError::Kind::kBadReply};
  Make();
  Slot();
  EXPECT_EQ(actuator_->lifecycle(), Lifecycle::kFault);
  EXPECT_EQ(servos_.activations, 1);
}

TEST_F(ActuatorTest, ATrippedBusWatchdogIsReArmedByTheSlowReads) {
  config_.slow_read_period_s = 0.2;  // each servo every 0.2 s, one of them every 0.1 s
  Make();
  Slot();
  Coil(300.0);
  for (int i = 0; i < 200; ++i) Move(1.0);  // 0.4 s
  EXPECT_EQ(servos_.rearms, 0) << "re-armed a watchdog that had not tripped";
  EXPECT_GE(servos_.health_reads, 4);
  // The process stalled past the watchdog: the servos stopped and now ignore every goal.
  servos_.watchdog_tripped = {true, true};
  servos_.goal_rad_s = {0.0, 0.0};
  const std::int64_t trip_ns = clock_.mono_ns;
  while (servos_.rearms == 0 && clock_.mono_ns - trip_ns < 1'000 * kMs) Move(1.0);
  EXPECT_EQ(servos_.rearms, 1);
  EXPECT_LE(clock_.mono_ns - trip_ns, 100 * kMs + 2 * 2 * kMs) << "re-armed late";
  Move(1.0);
  EXPECT_EQ(servos_.goal_rad_s, (std::array<double, 2>{1.0, -1.0})) << "not moving again";
}

TEST_F(ActuatorTest, TheMultiTurnPositionIsRestoredAfterAReboot) {
  config_.gate.max_coil_deg = 720.0;
  Make();
  Slot();
  Coil(400.0);
  StepOutput out = Move(1.0);
  ASSERT_NEAR(out.samples[0].rotation_deg, 400.0, 1e-9);
  // Overload in the stop: the coiling servo shuts down; its reading alerts.
  servos_.hardware_error[0] = 0x20;
  Move(1.0);
  ASSERT_EQ(actuator_->lifecycle(), Lifecycle::kFault);
  EXPECT_FALSE(servos_.torque());
  // Reconfigured at once: the reboot puts the position back within one turn.
  out = Slot();
  ASSERT_EQ(actuator_->lifecycle(), Lifecycle::kActive);
  EXPECT_EQ(servos_.reboots, 1);
  EXPECT_LT(servos_.position_rad[0], MockServoPair::kTurn);
  EXPECT_NEAR(out.samples[0].rotation_deg, 400.0, 1e-6) << "the reboot lost whole turns";
  EXPECT_NEAR(out.samples[1].rotation_deg, 400.0, 1e-6);
  // Later readings keep the restored turns.
  Coil(10.0);
  out = Slot();
  EXPECT_NEAR(out.samples[0].rotation_deg, 410.0, 1e-6);
  EXPECT_NEAR(out.samples[0].position_rad, 410.0 * kDegToRad, 1e-6);
}

TEST_F(ActuatorTest, AFreshCommandGoesOutBetweenSlotsAndItsLatencyIsReported) {
  Make();
  Slot();
  Coil(300.0);
  Slot();
  clock_.Advance(kMs / 2);  // well before the next slot
  Command(2.0);
  const std::int64_t write_ns = clock_.RealtimeNs();
  const std::size_t writes = servos_.writes.size();
  const StepOutput& fresh = actuator_->Step(input_);
  EXPECT_FALSE(fresh.publish) << "a fresh goal is no full cycle";
  EXPECT_LT(fresh.cycle_us, 0.0);
  ASSERT_EQ(servos_.writes.size(), writes + 1);
  EXPECT_EQ(servos_.writes.back(), (std::array<double, 2>{2.0, -2.0}));
  EXPECT_DOUBLE_EQ(fresh.emg_to_bus_us, 1000.0);  // the EMG sample 1 ms before the write
  EXPECT_EQ(fresh.next_step_ns, next_ns_);        // the slot stays where it was
  EXPECT_EQ(actuator_->taken_command_count(), input_.command_count);
  // A wake-up without a new command writes nothing.
  actuator_->Step(input_);
  EXPECT_EQ(servos_.writes.size(), writes + 1);
  // The slot's sample reports that first write of the motion and its command's origin.
  const StepOutput& out = Slot();
  ASSERT_TRUE(out.publish);
  EXPECT_EQ(out.samples[0].goal_write_time_ns, write_ns);
  EXPECT_EQ(out.origin_time_ns, input_.command.origin_time_ns);
  EXPECT_GE(out.cycle_us, 0.0);
  EXPECT_LT(out.emg_to_bus_us, 0.0) << "the same goal reported twice";
}

TEST_F(ActuatorTest, AStopIsReportedWithoutAnOrigin) {
  Make();
  Slot();
  Coil(300.0);
  Move(2.0);
  clock_.AdvanceTo(next_ns_);
  const std::int64_t stop_ns = clock_.RealtimeNs();
  Command(0.0);
  const StepOutput& out = Slot();
  EXPECT_EQ(out.samples[0].stop_reason, StopReason::kNoCommand);
  EXPECT_EQ(out.samples[0].goal_write_time_ns, stop_ns);
  EXPECT_EQ(out.origin_time_ns, 0);
}

TEST_F(ActuatorTest, ALateSlotIsCountedAsAnOverrun) {
  Make();
  Slot();
  Slot();
  EXPECT_EQ(actuator_->overruns(), 0u);
  clock_.Advance(5 * kMs);  // the machine held the loop
  Slot();
  EXPECT_EQ(actuator_->overruns(), 1u);
}

TEST_F(ActuatorTest, ShutdownStopsTheMotorsAndTurnsTorqueOff) {
  Make();
  Slot();
  Coil(300.0);
  Move(2.0);
  ASSERT_TRUE(Moving());
  const StepOutput& out = actuator_->Shutdown();
  EXPECT_FALSE(servos_.torque());
  EXPECT_FALSE(Moving());
  EXPECT_EQ(actuator_->lifecycle(), Lifecycle::kInactive);
  ASSERT_TRUE(out.publish);
  EXPECT_EQ(out.samples[0].lifecycle, Lifecycle::kInactive);
  EXPECT_DOUBLE_EQ(out.samples[0].goal_velocity_rad_s, 0.0);
  EXPECT_FALSE(out.samples[1].torque_enabled);
}

TEST_F(ActuatorTest, AnInvalidConfigIsRefusedNamingTheField) {
  config_.bus_fault_after_ms = -1.0;
  try {
    Make();
    FAIL() << "accepted bus_fault_after_ms -1";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("bus_fault_after_ms"), std::string::npos);
  }
}

}  // namespace
}  // namespace tentacle::actuation
