// The actuation logic between control's velocity command and a ServoPair, stepped by the
// service's bus loop: the lifecycle (UNCONFIGURED -> INACTIVE -> ACTIVE, FAULT), configuration
// and reconnection, activation with retries, the fault rule (a lost device at once; timeouts only
// when they last bus_fault_after_ms), the command gate (stale command, lost control, both travel
// stops), the rest frame, the multi-turn restore after a servo reboot, the bus-watchdog re-arm
// with the slow reads, and the latency reports. No middleware: plain structs in and out, and the
// clocks through Clock, so every rule is unit-tested against a scripted servo pair.
//
// Two kinds of bus traffic: a fresh command goes out at once as a goal-only write (no reply to
// wait for), so it reaches the servos without waiting up to a period for the next slot, the
// largest part of the EMG-to-bus latency (docs/benchmarks.md); and every period (1 / bus_rate_hz)
// a full cycle writes the gate's goal, reads both servos' state and returns it to publish, which
// also stops the motors within a period of the command's timeout when no command comes.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "tentacle/actuation/command_gate.h"
#include "tentacle/actuation/servo_pair.h"

namespace tentacle::actuation {

/// The motors are powered only while kActive. Transitions, all inside Step():
///   kUnconfigured -> kInactive   the servos configured (else retried every reconnect_period_s)
///   kInactive -> kActive         torque on (auto_activate), a lost reply retried
///   kActive -> kFault            a lost device, a hardware alert, bus errors lasting
///                                bus_fault_after_ms, or torque that cannot be enabled: torque
///                                off, bus closed; reconfigured at the next step, then every
///                                reconnect_period_s. After it only a fresh command moves.
///   Shutdown(): torque off -> kInactive (kUnconfigured when never configured).
enum class Lifecycle : std::uint8_t { kUnconfigured, kInactive, kActive, kFault };
const char* LifecycleName(Lifecycle lifecycle);  ///< "UNCONFIGURED", "INACTIVE", ...

struct ActuatorConfig {
  GateConfig gate;
  double bus_rate_hz = 500.0;  ///< full bus cycles per second
  /// A FAULT needs this many failed exchanges in a row, lasting at least bus_fault_after_ms (a
  /// lost device is a FAULT at once): a machine that stalls the loop a few ms has no broken bus.
  std::uint32_t max_consecutive_bus_errors = 5;
  double bus_fault_after_ms = 50.0;
  double reconnect_period_s = 2.0;  ///< between configuration attempts after a failure
  double slow_read_period_s = 0.2;  ///< per servo: voltage, temperature, hardware error, watchdog
  bool auto_activate = true;        ///< torque on as soon as configured

  /// Empty when valid, otherwise the offending field and its range.
  std::string Validate() const;
};

/// The clocks the actuator reads when a bus exchange starts and ends: monotonic for timeouts and
/// periods, realtime for the times it publishes (comparable with the EMG sample's origin).
class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::int64_t MonotonicNs() const = 0;
  virtual std::int64_t RealtimeNs() const = 0;
};

struct ActuatorInput {
  Command command;                  ///< the newest command (received_s < 0: none yet)
  std::uint64_t command_count = 0;  ///< commands received so far: a new value is a fresh command
  bool control_alive = false;       ///< control's command writer is alive (liveliness)
};

/// One servo's state as published (MotorState).
struct MotorSample {
  std::uint8_t motor_id = 0;
  Lifecycle lifecycle = Lifecycle::kUnconfigured;
  bool torque_enabled = false;
  double position_rad = 0.0;  ///< shaft angle since the rest position, rad
  double velocity_rad_s = 0.0;
  double goal_velocity_rad_s = 0.0;  ///< the goal last written, rad/s
  double current_ma = 0.0;
  std::uint8_t hardware_error = 0;
  double input_voltage_v = 0.0;
  double temperature_c = 0.0;
  std::int64_t bus_time_ns = 0;  ///< CLOCK_REALTIME when the read completed
  /// CLOCK_REALTIME when the first goal of this sample's kind (moving or stopped) written since
  /// the previous sample reached the bus.
  std::int64_t goal_write_time_ns = 0;
  double rotation_deg = 0.0;  ///< coiling rotation since rest, by this servo's cable, deg
  StopReason stop_reason = StopReason::kNotActive;
};

struct StepOutput {
  /// CLOCK_MONOTONIC ns: step again at this time, or at a fresh command before it when
  /// wake_on_command (false while waiting to reconnect: commands cannot move the motors then).
  std::int64_t next_step_ns = 0;
  bool wake_on_command = true;
  bool publish = false;  ///< samples is a new pair to publish, [coiling, releasing]
  std::array<MotorSample, 2> samples{};
  std::int64_t origin_time_ns = 0;  ///< the reported goal's command origin (0: a stop)
  double emg_to_bus_us = -1.0;  ///< a moving goal's first write: its origin -> bus, us (< 0: none)
  double cycle_us = -1.0;       ///< a full bus cycle ran and took this long, us (< 0: none)
};

class Actuator {
 public:
  /// `servos` (UNCONFIGURED) and `clock` must outlive the actuator. Throws std::invalid_argument
  /// on an invalid config, naming the field.
  Actuator(const ActuatorConfig& config, ServoPair& servos, const Clock& clock);

  /// One step of the bus loop: configures (or waits to), activates, then either writes a fresh
  /// command's goal (woken by it well before the slot) or runs the slot's full cycle. The result
  /// stays valid until the next call. Allocates nothing unless the lifecycle changes or logs.
  const StepOutput& Step(const ActuatorInput& input);
  /// The clean stop: goal 0 and torque off, the idle samples to publish.
  const StepOutput& Shutdown();

  Lifecycle lifecycle() const { return state_; }
  /// ActuatorInput::command_count as last taken: the loop waits for a different one.
  std::uint64_t taken_command_count() const { return taken_command_; }
  /// Slot starts more than half a period late since construction.
  std::uint64_t overruns() const { return overruns_; }

 private:
  struct Gated {
    GateOutput out;
    Command command;
    std::uint64_t command_count = 0;
    double now_s = 0.0;
  };
  struct Report {  // the first stop [0] / moving goal [1] written since the last sample
    bool pending = false;
    std::int64_t write_time_ns = 0;
    std::int64_t origin_ns = 0;
  };

  double MonoS() const;
  bool TryConfigure();
  void Activate();
  void Fault(const std::string& why);
  Gated Gate(const ActuatorInput& input);
  void RecordLatency(const Gated& g, std::int64_t write_time_ns);
  void WriteFreshGoal(const ActuatorInput& input);
  void OnBusError(const ServoError& error, double now_s);
  void Cycle(const ActuatorInput& input);
  void Unwrap();
  void SlowRead();
  void PublishIdle();
  void CountSlot(std::int64_t end_ns);

  ActuatorConfig config_;
  CommandGate gate_;
  ServoPair& servos_;
  const Clock& clock_;
  std::int64_t period_ns_;
  StepOutput out_;
  Lifecycle state_ = Lifecycle::kUnconfigured;
  std::string last_configure_error_;
  std::uint64_t taken_command_ = 0;
  std::uint64_t last_written_command_ = 0;
  std::array<double, 2> last_written_goal_{0.0, 0.0};
  StopReason last_written_reason_ = StopReason::kNoCommand;
  std::array<Report, 2> reports_{};
  std::uint32_t consecutive_errors_ = 0;
  double first_error_s_ = 0.0;  // when the current run of failed exchanges began
  std::array<ServoReading, 2> readings_{};
  bool rest_known_ = false;
  std::array<double, 2> rest_rad_{0.0, 0.0};
  std::array<double, 2> turn_offset_rad_{0.0, 0.0};    // whole turns a reboot took away
  std::array<double, 2> last_position_rad_{0.0, 0.0};  // the newest reading, offset applied
  std::array<bool, 2> rebooted_{false, false};
  double rotation_deg_ = 0.0;
  std::array<MotorSample, 2> samples_{};
  std::int64_t next_slow_read_ns_ = 0;
  std::size_t slow_index_ = 0;
  // The slot schedule and its overruns, reported every 10 s.
  std::int64_t slot_ns_ = 0;
  bool started_ = false;
  std::uint64_t overruns_ = 0, window_overruns_ = 0, window_cycles_ = 0;
  std::int64_t window_start_ns_ = 0;
};

}  // namespace tentacle::actuation
