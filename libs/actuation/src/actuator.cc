// The actuation logic over a ServoPair: lifecycle, fault rule, gate, frames, latency reports.
#include "tentacle/actuation/actuator.h"

#include <cmath>
#include <stdexcept>

#include <spdlog/spdlog.h>

namespace tentacle::actuation {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRadToDeg = 180.0 / kPi;

}  // namespace

const char* LifecycleName(Lifecycle lifecycle) {
  switch (lifecycle) {
    case Lifecycle::kUnconfigured:
      return "UNCONFIGURED";
    case Lifecycle::kInactive:
      return "INACTIVE";
    case Lifecycle::kActive:
      return "ACTIVE";
    case Lifecycle::kFault:
      return "FAULT";
  }
  return "?";
}

std::string ActuatorConfig::Validate() const {
  if (!(bus_rate_hz >= 10 && bus_rate_hz <= 4000)) return "bus_rate_hz: outside 10..4000";
  if (max_consecutive_bus_errors == 0) return "max_consecutive_bus_errors: must be >= 1";
  if (!(reconnect_period_s > 0 && reconnect_period_s <= 3600)) {
    return "reconnect_period_s: outside (0, 3600]";
  }
  if (!(slow_read_period_s > 0 && slow_read_period_s <= 60)) {
    return "slow_read_period_s: outside (0, 60]";
  }
  if (!(bus_fault_after_ms >= 0 && bus_fault_after_ms <= 1000)) {
    return "bus_fault_after_ms: outside [0, 1000]";
  }
  return gate.Validate();
}

namespace {
const ActuatorConfig& Checked(const ActuatorConfig& config) {
  const std::string problem = config.Validate();
  if (!problem.empty()) throw std::invalid_argument(problem);
  return config;
}
}  // namespace

Actuator::Actuator(const ActuatorConfig& config, ServoPair& servos, const Clock& clock)
    : config_(Checked(config)),
      gate_(config.gate),
      servos_(servos),
      clock_(clock),
      period_ns_(static_cast<std::int64_t>(1e9 / config.bus_rate_hz)) {
  const auto ids = servos_.ids();
  for (std::size_t i = 0; i < 2; ++i) samples_[i].motor_id = ids[i];
}

double Actuator::MonoS() const { return static_cast<double>(clock_.MonotonicNs()) / 1e9; }

const StepOutput& Actuator::Step(const ActuatorInput& input) {
  out_.publish = false;
  out_.origin_time_ns = 0;
  out_.emg_to_bus_us = -1.0;
  out_.cycle_us = -1.0;
  out_.wake_on_command = true;
  const std::int64_t start = clock_.MonotonicNs();
  if (!started_) {
    started_ = true;
    slot_ns_ = window_start_ns_ = start;
  }
  if (state_ == Lifecycle::kUnconfigured || state_ == Lifecycle::kFault) {
    if (!TryConfigure()) {
      PublishIdle();
      // The next slot is when the wait ends: that attempt runs a full cycle on time.
      out_.next_step_ns = slot_ns_ =
          start + static_cast<std::int64_t>(config_.reconnect_period_s * 1e9);
      out_.wake_on_command = false;
      return out_;
    }
  }
  if (state_ == Lifecycle::kInactive && config_.auto_activate) {
    Activate();
    if (state_ == Lifecycle::kFault) {  // the bus is closed: reconfigure at once
      out_.next_step_ns = start;
      return out_;
    }
  }
  const std::int64_t now = clock_.MonotonicNs();
  if (now < slot_ns_ - period_ns_ / 4) {
    WriteFreshGoal(input);  // woken by a command well before the slot
  } else {
    // A command in the last quarter before the slot starts the cycle early, so the cycles fall
    // on commands (which they write first) and the command after finds the bus free.
    const std::int64_t late_ns = now - slot_ns_;
    slot_ns_ = now + period_ns_;
    Cycle(input);
    const std::int64_t end = clock_.MonotonicNs();
    out_.cycle_us = static_cast<double>(end - now) / 1e3;
    // Late: the slot came more than half a period ago (the machine held this thread).
    if (late_ns > period_ns_ / 2) {
      ++overruns_;
      ++window_overruns_;
    }
    CountSlot(end);
  }
  out_.next_step_ns = slot_ns_;
  return out_;
}

// Overruns are reported every 10 s (the bus_cycle metric shows every cycle live): a late cycle
// now and then on a shared machine is no fault, a tenth of them is.
void Actuator::CountSlot(std::int64_t end_ns) {
  ++window_cycles_;
  if (end_ns - window_start_ns_ < 10'000'000'000) return;
  if (window_overruns_ > 0) {
    const double share =
        static_cast<double>(window_overruns_) / static_cast<double>(window_cycles_);
    spdlog::log(share > 0.1 ? spdlog::level::warn : spdlog::level::info,
                "{} of {} bus cycles in the last 10 s started over half their {} us period late "
                "({} since start)",
                window_overruns_, window_cycles_, period_ns_ / 1000, overruns_);
  }
  window_overruns_ = 0;
  window_cycles_ = 0;
  window_start_ns_ = end_ns;
}

bool Actuator::TryConfigure() {
  try {
    const ServoConfigureReport report = servos_.Configure();
    const auto ids = servos_.ids();
    for (std::size_t i = 0; i < 2; ++i) {
      if (!report.rebooted[i]) continue;
      spdlog::warn(
          "ID {} reported hardware error 0x{:02x}; rebooted it (its multi-turn position "
          "restarts within one turn and is restored from the last reading)",
          ids[i], report.hardware_error[i]);
      rebooted_[i] = true;
    }
    spdlog::info("servos {} and {} configured {}", ids[0], ids[1], report.description);
    state_ = Lifecycle::kInactive;
    consecutive_errors_ = 0;
    // The rest position is taken once, at the first cycle (the tentacle is extended when
    // actuation starts). A reconfiguration after a fault keeps it: the servos' multi-turn
    // position survives a bus error, but not a reboot, which Unwrap() makes up for.
    return true;
  } catch (const std::exception& error) {
    if (last_configure_error_ != error.what()) {
      spdlog::error("cannot configure the servo bus: {}", error.what());
      last_configure_error_ = error.what();
    }
    servos_.Release();
    if (state_ != Lifecycle::kFault) state_ = Lifecycle::kUnconfigured;
    return false;
  }
}

void Actuator::Activate() {
  // Enabling torque is idempotent: a reply lost to a busy machine is tried again, as many times
  // as a bus cycle may fail in a row.
  for (std::uint32_t attempt = 1;; ++attempt) {
    try {
      servos_.Activate();
      state_ = Lifecycle::kActive;
      spdlog::info("ACTIVE: torque on");
      return;
    } catch (const ServoError& error) {
      if (error.kind() != ServoError::Kind::kTimeout ||
          attempt >= config_.max_consecutive_bus_errors) {
        Fault(std::string("cannot enable torque: ") + error.what());
        return;
      }
      spdlog::warn("enabling torque, attempt {} of {}: {}", attempt,
                   config_.max_consecutive_bus_errors, error.what());
    } catch (const std::exception& error) {
      Fault(std::string("cannot enable torque: ") + error.what());
      return;
    }
  }
}

void Actuator::Fault(const std::string& why) {
  spdlog::error("FAULT: {}; torque off, retrying in {} s", why, config_.reconnect_period_s);
  servos_.Deactivate();
  servos_.Release();
  state_ = Lifecycle::kFault;
  last_configure_error_.clear();
  PublishIdle();
}

Actuator::Gated Actuator::Gate(const ActuatorInput& input) {
  Gated g;
  g.command = input.command;
  g.command_count = input.command_count;
  taken_command_ = input.command_count;
  GateInput in;
  in.now_s = g.now_s = MonoS();
  in.command = g.command;
  in.control_alive = input.control_alive;
  in.active = state_ == Lifecycle::kActive;
  in.rotation_deg = rest_known_ ? rotation_deg_ : 0.0;
  g.out = gate_.Update(in);
  return g;
}

// Notes when this goal (of this command, or this stop) first reached the bus. Fresh commands go
// out between the cycles, so one sample may follow several; it reports the first of those of
// its own kind, moving or stopped (the write time and the command's origin, the EMG sample): a
// motion's first goal is then never hidden behind the next one, nor behind the zero command
// before it (the session's response trials), and the session measures what the metric does.
void Actuator::RecordLatency(const Gated& g, std::int64_t write_time_ns) {
  if (g.command_count == last_written_command_ && g.out.servo_goal_rad_s == last_written_goal_ &&
      g.out.reason == last_written_reason_) {
    return;
  }
  last_written_command_ = g.command_count;
  last_written_goal_ = g.out.servo_goal_rad_s;
  last_written_reason_ = g.out.reason;
  const bool moving = g.out.reason == StopReason::kNone;
  if (moving) {
    out_.emg_to_bus_us = static_cast<double>(write_time_ns - g.command.origin_time_ns) / 1e3;
  }
  Report& report = reports_[moving ? 1 : 0];
  if (!report.pending) {
    report.pending = true;
    report.write_time_ns = write_time_ns;
    report.origin_ns = moving ? g.command.origin_time_ns : 0;
  }
}

void Actuator::WriteFreshGoal(const ActuatorInput& input) {
  if (input.command_count == taken_command_) return;  // a wake-up without a new command
  if (state_ != Lifecycle::kActive) {
    // Not powered: nothing to write, but the command is taken, or the wait for the next one
    // would return at once and the real-time loop spin until the slot.
    taken_command_ = input.command_count;
    return;
  }
  const Gated g = Gate(input);
  const std::int64_t write_time = clock_.RealtimeNs();
  try {
    servos_.Write(g.out.servo_goal_rad_s);
  } catch (const ServoError& error) {
    OnBusError(error, g.now_s);
    return;
  }
  RecordLatency(g, write_time);
}

// A failed exchange: a lost device is a FAULT at once; timeouts and bad replies only when they
// go on for max_consecutive_bus_errors exchanges and bus_fault_after_ms.
void Actuator::OnBusError(const ServoError& error, double now_s) {
  if (consecutive_errors_++ == 0) first_error_s_ = now_s;
  const double failing_ms = (MonoS() - first_error_s_) * 1000.0;
  if (error.kind() == ServoError::Kind::kDeviceLost ||
      (consecutive_errors_ >= config_.max_consecutive_bus_errors &&
       failing_ms >= config_.bus_fault_after_ms)) {
    Fault(error.what() + (consecutive_errors_ > 1 ? fmt::format(" ({} failed cycles in {:.0f} ms)",
                                                                consecutive_errors_, failing_ms)
                                                  : std::string()));
  } else if (consecutive_errors_ <= config_.max_consecutive_bus_errors) {
    spdlog::warn("bus error {} ({} allowed, and {} ms): {}", consecutive_errors_,
                 config_.max_consecutive_bus_errors, config_.bus_fault_after_ms, error.what());
  }
}

void Actuator::Cycle(const ActuatorInput& input) {
  const Gated g = Gate(input);
  const GateOutput& gate = g.out;
  const std::int64_t write_time = clock_.RealtimeNs();
  bool healthy = true;
  try {
    servos_.Write(gate.servo_goal_rad_s);
    healthy = servos_.Read(readings_);
    consecutive_errors_ = 0;
  } catch (const ServoError& error) {
    OnBusError(error, g.now_s);
    return;
  }
  const std::int64_t bus_time = clock_.RealtimeNs();
  Unwrap();
  if (!rest_known_) {
    // The tentacle is fully extended when actuation starts (docs/actuation.md): that is rest.
    rest_rad_ = {readings_[0].position_rad, readings_[1].position_rad};
    rest_known_ = true;
  }
  rotation_deg_ =
      (readings_[0].position_rad - rest_rad_[0]) * config_.gate.coil_servo_sign * kRadToDeg;
  RecordLatency(g, write_time);
  const Report report = reports_[gate.reason == StopReason::kNone ? 1 : 0];
  for (Report& r : reports_) r.pending = false;  // this sample reports the window
  if (!healthy) {
    Fault("hardware alert from the servos:" + servos_.AlertDetail());
    return;
  }
  SlowRead();
  for (std::size_t i = 0; i < 2; ++i) {
    MotorSample& m = samples_[i];
    const ServoReading& r = readings_[i];
    m.motor_id = r.id;
    m.lifecycle = state_;
    m.torque_enabled = state_ == Lifecycle::kActive;
    m.position_rad = r.position_rad - rest_rad_[i];
    m.velocity_rad_s = r.velocity_rad_s;
    m.goal_velocity_rad_s = gate.servo_goal_rad_s[i];
    m.current_ma = r.current_ma;
    m.bus_time_ns = bus_time;
    m.goal_write_time_ns = report.write_time_ns;
    // Each servo turns by its sign times the coiling: both report the same rotation.
    const int sign = i == 0 ? config_.gate.coil_servo_sign : config_.gate.release_servo_sign;
    m.rotation_deg = (r.position_rad - rest_rad_[i]) * sign * kRadToDeg;
    m.stop_reason = gate.reason;
  }
  out_.samples = samples_;
  out_.publish = true;
  out_.origin_time_ns = report.origin_ns;
}

// A rebooted servo's position restarts within one turn (0..360 deg), which would put the rest
// position, the coiling stop and the extension stop off by whole turns. The shaft barely moves
// while a servo is shut down, so the whole turns that bring the reading nearest the last one
// before the reboot are added back (right while it moved less than half a turn).
void Actuator::Unwrap() {
  constexpr double kTurn = 2.0 * kPi;
  for (std::size_t i = 0; i < 2; ++i) {
    double position = readings_[i].position_rad + turn_offset_rad_[i];
    if (rebooted_[i] && rest_known_) {
      const double turns = std::round((last_position_rad_[i] - position) / kTurn);
      turn_offset_rad_[i] += turns * kTurn;
      position += turns * kTurn;
      spdlog::warn(
          "ID {}: multi-turn position restored after the reboot ({:+.0f} turn(s); "
          "{:.1f} deg from the last reading before it)",
          readings_[i].id, turns, (position - last_position_rad_[i]) * kRadToDeg);
    }
    rebooted_[i] = false;
    readings_[i].position_rad = position;
    last_position_rad_[i] = position;
  }
}

void Actuator::SlowRead() {
  const std::int64_t now = clock_.MonotonicNs();
  if (now < next_slow_read_ns_) return;
  next_slow_read_ns_ =
      now + static_cast<std::int64_t>(config_.slow_read_period_s * 1000 / 2) * 1'000'000;
  // One servo per slow read, alternating: keeps the bus cycle short.
  const std::size_t i = slow_index_++ % 2;
  try {
    const ServoHealth health = servos_.ReadHealth(i);
    samples_[i].input_voltage_v = health.input_voltage_v;
    samples_[i].temperature_c = health.temperature_c;
    samples_[i].hardware_error = health.hardware_error;
    // A stall of this process longer than the bus watchdog stopped the servo, which now ignores
    // every goal until the watchdog is cleared, silently: goals go out without a reply. This
    // process is running again, so re-arm it; the gate still lets only fresh commands through.
    if (health.watchdog_tripped) {
      spdlog::warn("ID {}: the bus watchdog tripped (no instruction for over {} ms); re-armed",
                   readings_[i].id, servos_.watchdog_ms());
      servos_.RearmWatchdog();
    }
  } catch (const ServoError& error) {
    spdlog::warn("slow read of ID {}: {}", readings_[i].id, error.what());
  }
}

void Actuator::PublishIdle() {
  for (MotorSample& m : samples_) {
    m.lifecycle = state_;
    m.torque_enabled = false;
    m.goal_velocity_rad_s = 0.0;
    m.stop_reason = StopReason::kNotActive;
  }
  out_.samples = samples_;
  out_.publish = true;
  out_.origin_time_ns = 0;
}

const StepOutput& Actuator::Shutdown() {
  out_.emg_to_bus_us = -1.0;
  out_.cycle_us = -1.0;
  const bool configured = state_ == Lifecycle::kInactive || state_ == Lifecycle::kActive;
  if (configured) {
    servos_.Deactivate();
    spdlog::info("torque off; stopped");
  }
  state_ = configured ? Lifecycle::kInactive : Lifecycle::kUnconfigured;
  PublishIdle();
  return out_;
}

}  // namespace tentacle::actuation
