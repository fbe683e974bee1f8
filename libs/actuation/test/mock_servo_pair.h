// A scripted servo pair and clock for the Actuator's unit tests: the test sets positions,
// currents, bus errors, hardware errors (a shutdown, recovered by the reboot in Configure(),
// which puts the position back within one turn) and bus-watchdog trips (goals ignored until
// re-armed), and reads back what the actuator did. Every call is checked against the lifecycle
// servo_pair.h documents; a call in the wrong state is a test failure.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "tentacle/actuation/actuator.h"
#include "tentacle/actuation/servo_pair.h"

namespace tentacle::actuation::testing {

class ScriptedClock : public Clock {
 public:
  static constexpr std::int64_t kRealtimeOffsetNs = 1'700'000'000'000'000'000;
  std::int64_t MonotonicNs() const override { return mono_ns; }
  std::int64_t RealtimeNs() const override { return mono_ns + kRealtimeOffsetNs; }
  double MonotonicS() const { return static_cast<double>(mono_ns) / 1e9; }
  void Advance(std::int64_t ns) { mono_ns += ns; }
  void AdvanceTo(std::int64_t ns) {
    if (ns > mono_ns) mono_ns = ns;
  }
  std::int64_t mono_ns = 5'000'000'000;
};

class MockServoPair : public ServoPair {
 public:
  enum class State { kUnconfigured, kInactive, kActive };
  static constexpr double kTurn = 2.0 * 3.14159265358979323846;

  explicit MockServoPair(ScriptedClock& clock) : clock_(clock) {}

  // --- the script ---
  std::array<double, 2> position_rad{3.0, -5.0};  ///< multi-turn, as the servos count
  std::array<double, 2> velocity_rad_s{0.0, 0.0};
  std::array<double, 2> current_ma{0.0, 0.0};
  /// Nonzero: the servo is in shutdown (torque off, Read() alerts) until a Configure() reboots it.
  std::array<std::uint8_t, 2> hardware_error{0, 0};
  /// The servo's bus watchdog stopped it: goals are ignored until RearmWatchdog().
  std::array<bool, 2> watchdog_tripped{false, false};
  int configure_failures = 0;                    ///< the next Configure()s throw
  std::deque<ServoError::Kind> activate_errors;  ///< the next Activate()s throw these
  /// While > 0 (or < 0: for ever) every Read() fails with fail_kind, and a Write() too when the
  /// device is lost; each failure counts down.
  int failing_exchanges = 0;
  ServoError::Kind fail_kind = ServoError::Kind::kTimeout;
  std::int64_t exchange_ns = 200'000;   ///< a successful Read()'s duration
  std::int64_t timeout_ns = 3'000'000;  ///< a failed Read()'s duration (the reply timeout)

  // --- what the actuator did ---
  State state = State::kUnconfigured;
  std::array<double, 2> goal_rad_s{0.0, 0.0};  ///< the goals the servos follow
  std::vector<std::array<double, 2>> writes;   ///< every Write(), followed or not
  bool record_writes = true;                   ///< false: `writes` stays as is (no allocation)
  int configures = 0, activations = 0, deactivations = 0, rearms = 0, reboots = 0;
  int health_reads = 0;

  bool torque() const { return state == State::kActive; }

  std::array<std::uint8_t, 2> ids() const override { return {1, 2}; }
  double watchdog_ms() const override { return 100.0; }

  ServoConfigureReport Configure() override {
    EXPECT_EQ(state, State::kUnconfigured) << "Configure() while configured";
    ++configures;
    if (configure_failures > 0) {
      --configure_failures;
      throw ServoError(ServoError::Kind::kTimeout, "ID 1: no reply to Ping");
    }
    ServoConfigureReport report;
    for (std::size_t i = 0; i < 2; ++i) {
      if (hardware_error[i] == 0) continue;
      // The reboot: the position restarts within one turn, the error is gone.
      report.rebooted[i] = true;
      report.hardware_error[i] = hardware_error[i];
      hardware_error[i] = 0;
      position_rad[i] -= std::floor(position_rad[i] / kTurn) * kTurn;
      ++reboots;
    }
    watchdog_tripped = {false, false};  // configuring clears it
    goal_rad_s = {0.0, 0.0};
    report.description = "on the mock";
    state = State::kInactive;
    return report;
  }
  void Activate() override {
    EXPECT_EQ(state, State::kInactive) << "Activate() while not INACTIVE";
    ++activations;
    if (!activate_errors.empty()) {
      const ServoError::Kind kind = activate_errors.front();
      activate_errors.pop_front();
      throw ServoError(kind, "ID 2: Torque Enable: no reply");
    }
    goal_rad_s = {0.0, 0.0};
    state = State::kActive;
  }
  void Deactivate() noexcept override {
    ++deactivations;
    if (state == State::kUnconfigured) return;
    goal_rad_s = {0.0, 0.0};
    state = State::kInactive;
  }
  void Release() noexcept override { state = State::kUnconfigured; }

  void Write(const std::array<double, 2>& goal) override {
    EXPECT_NE(state, State::kUnconfigured) << "Write() while UNCONFIGURED";
    if (failing_exchanges != 0 && fail_kind == ServoError::Kind::kDeviceLost) Fail();
    if (record_writes) writes.push_back(goal);
    for (std::size_t i = 0; i < 2; ++i) {
      if (!watchdog_tripped[i] && hardware_error[i] == 0) goal_rad_s[i] = goal[i];
    }
  }
  bool Read(std::array<ServoReading, 2>& readings) override {
    EXPECT_NE(state, State::kUnconfigured) << "Read() while UNCONFIGURED";
    if (failing_exchanges != 0) Fail();
    clock_.Advance(exchange_ns);
    for (std::size_t i = 0; i < 2; ++i) {
      readings[i] = {ids()[i], position_rad[i], velocity_rad_s[i], current_ma[i]};
    }
    return hardware_error[0] == 0 && hardware_error[1] == 0;
  }
  std::string AlertDetail() const override { return " ID 1: overload (mock)"; }
  ServoHealth ReadHealth(std::size_t index) override {
    EXPECT_NE(state, State::kUnconfigured) << "ReadHealth() while UNCONFIGURED";
    ++health_reads;
    ServoHealth health;
    health.input_voltage_v = 12.0;
    health.temperature_c = 30.0 + static_cast<double>(index);
    health.hardware_error = hardware_error[index];
    health.watchdog_tripped = watchdog_tripped[index];
    return health;
  }
  void RearmWatchdog() override {
    EXPECT_NE(state, State::kUnconfigured) << "RearmWatchdog() while UNCONFIGURED";
    ++rearms;
    watchdog_tripped = {false, false};
  }

 private:
  [[noreturn]] void Fail() {
    if (failing_exchanges > 0) --failing_exchanges;
    if (fail_kind == ServoError::Kind::kTimeout) clock_.Advance(timeout_ns);
    throw ServoError(fail_kind, "ID 1: Sync Read: no reply within 3 ms");
  }

  ScriptedClock& clock_;
};

}  // namespace tentacle::actuation::testing
