// tentacle-actuation: drives the two cable servos over Protocol 2.0 in velocity mode (one cable
// reels in while the other pays out) from tentacle-control's velocity command, and publishes the
// motor state every bus cycle.
//
// Lifecycle: UNCONFIGURED (bus closed) -> INACTIVE (configured, torque off) -> ACTIVE (torque on)
// -> FAULT (an unrecoverable bus or hardware error: torque off, retry after reconnect_period_s).
// The motors are powered only while ACTIVE. Safety: zero velocity without a fresh command, when
// control's liveliness is lost, at maximum coiling and at full extension (CommandGate); torque
// off on shutdown and on FAULT; the servos' own bus watchdog stops them if this process dies.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

#include <spdlog/spdlog.h>

#include "tentacle/actuation/command_gate.h"
#include "tentacle/app/app.h"
#include "tentacle/app/realtime.h"
#include "tentacle/config/actuation_service.pb.h"
#include "tentacle/config/text_config.h"
#include "tentacle/dynamixel/control_table.h"
#include "tentacle/dynamixel/xm430_driver.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/writer.h"

namespace {

using tentacle::actuation::CommandGate;
using tentacle::actuation::GateConfig;
using tentacle::actuation::StopReason;
namespace dxl = tentacle::dynamixel;
namespace msg = tentacle::msg;
namespace transport = tentacle::transport;

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

std::string CheckConfig(const tentacle::config::ActuationServiceConfig& c) {
  if (c.device().empty()) return "device: empty";
  if (dxl::xm430::CodeOfBaud(static_cast<int>(c.baud())) < 0) {
    return "baud: " + std::to_string(c.baud()) + " is not a Dynamixel baud rate";
  }
  if (c.coil_id() > dxl::kMaxId || c.release_id() > dxl::kMaxId || c.coil_id() == c.release_id()) {
    return "coil_id/release_id: two different IDs in 0..252 are needed";
  }
  if (!(c.bus_rate_hz() >= 10 && c.bus_rate_hz() <= 4000)) return "bus_rate_hz: outside 10..4000";
  if (!(c.reply_timeout_ms() > 0 && c.reply_timeout_ms() < 100)) {
    return "reply_timeout_ms: outside (0, 100)";
  }
  if (c.bus_watchdog_ms() > 127 * 20 || c.bus_watchdog_ms() % 20 != 0) {
    return "bus_watchdog_ms: a multiple of 20 up to 2540";
  }
  if (!(c.velocity_limit_rad_s() > 0) ||
      dxl::xm430::VelocityRaw(c.velocity_limit_rad_s()) > 1023) {
    return "velocity_limit_rad_s: must be in (0, 24.5]";
  }
  if (c.max_consecutive_bus_errors() == 0) return "max_consecutive_bus_errors: must be >= 1";
  if (!(c.reconnect_period_s() > 0 && c.reconnect_period_s() <= 3600)) {
    return "reconnect_period_s: outside (0, 3600]";
  }
  if (!(c.slow_read_period_s() > 0 && c.slow_read_period_s() <= 60)) {
    return "slow_read_period_s: outside (0, 60]";
  }
  if (!(c.command_timeout_ms() >= 0 && c.command_timeout_ms() <= 1000)) {
    return "command_timeout_ms: outside [0, 1000] (0: the topic's deadline)";
  }
  if (!(c.max_coil_deg() > 0 && c.max_coil_deg() <= 3600)) return "max_coil_deg: outside (0, 3600]";
  if (!(c.bus_fault_after_ms() >= 0 && c.bus_fault_after_ms() <= 1000)) {
    return "bus_fault_after_ms: outside [0, 1000]";
  }
  if (!(c.profile_acceleration_rad_s2() >= 0) || c.profile_acceleration_rad_s2() > 12000) {
    return "profile_acceleration_rad_s2: outside [0, 12000]";
  }
  if (c.return_delay_us() > 508 || c.return_delay_us() % 2 != 0) {
    return "return_delay_us: an even number up to 508";
  }
  return {};
}

class ActuationService {
 public:
  ActuationService(tentacle::app::App& app, const tentacle::config::ActuationServiceConfig& config,
                   transport::Node& node)
      : app_(app), config_(config), node_(node), gate_(MakeGate(config)),
        bus_metric_(node.Metric("emg_to_bus")), cycle_metric_(node.Metric("bus_cycle")) {
    state_writer_ = node_.CreateWriter<msg::MotorState>(transport::topic::kMotorState);
    command_reader_ = node_.CreateReader<msg::VelocityCommand>(
        transport::topic::kVelocityCommand,
        [this](const msg::VelocityCommand& command, const transport::ReceiveInfo&) {
          {
            std::lock_guard<std::mutex> lock(command_mutex_);
            command_.velocity_rad_s = command.velocity_rad_s();
            command_.enable = command.enable();
            command_.received_s = MonoS();
            command_.origin_time_ns = command.header().origin_time_ns();
            ++command_count_;
          }
          command_arrived_.notify_one();
        });
  }

  // Two kinds of bus traffic: a fresh command goes out at once as a goal-only Sync Write (no
  // reply to wait for), so it reaches the servos without waiting up to a period for the next
  // slot, the largest part of the EMG-to-bus latency (docs/benchmarks.md); and every period a
  // full cycle writes the gate's goal, reads both servos' state and publishes it, which also
  // stops the motors within a period of the command's timeout when no command comes.
  void Run() {
    app_.EnterLoopRealtime("bus cycle");
    const auto period = std::chrono::nanoseconds(
        static_cast<std::int64_t>(1e9 / config_.bus_rate_hz()));
    auto next = std::chrono::steady_clock::now();
    // Overruns are counted and reported every 10 s (the bus_cycle metric shows every cycle
    // live): a late cycle now and then on a shared machine is no fault, a tenth of them is.
    std::uint64_t overruns = 0, window_overruns = 0, window_cycles = 0;
    auto window_start = std::chrono::steady_clock::now();
    while (!app_.StopRequested()) {
      ReportLifecycle();
      if (state_ == msg::ACTUATOR_UNCONFIGURED || state_ == msg::ACTUATOR_FAULT) {
        if (!TryConfigure()) {
          PublishIdle();
          app_.WaitFor(std::chrono::milliseconds(
              static_cast<int>(config_.reconnect_period_s() * 1000)));
          next = std::chrono::steady_clock::now();
          continue;
        }
      }
      if (state_ == msg::ACTUATOR_INACTIVE && config_.auto_activate()) {
        Activate();
        if (state_ == msg::ACTUATOR_FAULT) continue;  // the bus is closed: reconfigure first
      }
      const auto cycle_start = std::chrono::steady_clock::now();
      if (cycle_start < next - period / 4) {
        WriteFreshGoal();  // woken by a command well before the slot
      } else {
        // Late: the slot came more than half a period ago (the machine held this thread).
        if (cycle_start > next + period / 2) {
          ++overruns;
          ++window_overruns;
        }
        // A command in the last quarter before the slot starts the cycle early, so the cycles
        // fall on commands (which they write first) and the command after finds the bus free.
        next = cycle_start + period;
        Cycle();
        const auto now = std::chrono::steady_clock::now();
        cycle_metric_.Record(std::chrono::duration<double, std::micro>(now - cycle_start).count());
        ++window_cycles;
        if (now - window_start >= std::chrono::seconds(10)) {
          if (window_overruns > 0) {
            const double share = static_cast<double>(window_overruns) /
                                 static_cast<double>(window_cycles);
            spdlog::log(share > 0.1 ? spdlog::level::warn : spdlog::level::info,
                        "{} of {} bus cycles in the last 10 s started over half their {} us "
                        "period late ({} since start)",
                        window_overruns, window_cycles, period.count() / 1000, overruns);
          }
          window_overruns = 0;
          window_cycles = 0;
          window_start = now;
        }
      }
      WaitForCommandOrSlot(next);
    }
    Shutdown();
    ReportLifecycle();
  }

 private:
  // Until `slot` or a command newer than the last one cycled, whichever comes first.
  void WaitForCommandOrSlot(std::chrono::steady_clock::time_point slot) {
    std::unique_lock<std::mutex> lock(command_mutex_);
    command_arrived_.wait_until(lock, slot, [&] { return command_count_ != cycled_command_; });
  }

  // The lifecycle in the health samples (the monitor shows it), on every change.
  void ReportLifecycle() {
    if (reported_state_ == state_) return;
    reported_state_ = state_;
    switch (state_) {
      case msg::ACTUATOR_UNCONFIGURED: node_.SetLifecycle("UNCONFIGURED"); break;
      case msg::ACTUATOR_INACTIVE: node_.SetLifecycle("INACTIVE"); break;
      case msg::ACTUATOR_ACTIVE: node_.SetLifecycle("ACTIVE"); break;
      case msg::ACTUATOR_FAULT: node_.SetLifecycle("FAULT"); break;
    }
  }

  static GateConfig MakeGate(const tentacle::config::ActuationServiceConfig& c) {
    GateConfig g;
    const double topic_deadline_s =
        transport::QosFor(transport::topic::kVelocityCommand).deadline_ms / 1000.0;
    g.command_timeout_s = c.command_timeout_ms() > 0 ? c.command_timeout_ms() / 1000.0
                                                     : topic_deadline_s;
    g.max_coil_deg = c.max_coil_deg();
    g.extension_tolerance_deg = c.extension_tolerance_deg();
    g.velocity_limit_rad_s = c.velocity_limit_rad_s();
    g.coil_servo_sign = c.coil_servo_sign();
    g.release_servo_sign = c.release_servo_sign();
    return g;
  }

  static double MonoS() { return static_cast<double>(transport::MonotonicNs()) / 1e9; }

  bool TryConfigure() {
    try {
      dxl::Xm430Options options;
      options.ids = {static_cast<std::uint8_t>(config_.coil_id()),
                     static_cast<std::uint8_t>(config_.release_id())};
      options.bus_watchdog_units = static_cast<std::uint8_t>(config_.bus_watchdog_ms() / 20);
      options.velocity_limit_raw = dxl::xm430::VelocityRaw(config_.velocity_limit_rad_s());
      options.fast_sync_read = config_.fast_sync_read();
      // Profile Acceleration unit: 214.577 rev/min^2 = 0.37453 rad/s^2.
      options.profile_acceleration_raw = static_cast<std::int32_t>(
          std::lround(config_.profile_acceleration_rad_s2() / (214.577 * 2 * 3.14159265358979 / 3600)));
      pair_.reset();
      bus_.reset();
      tentacle::app::LowerSerialLatency(config_.device());
      bus_.emplace(tentacle::serial::SerialPort(config_.device(), static_cast<int>(config_.baud())),
                   std::chrono::microseconds(static_cast<int>(config_.reply_timeout_ms() * 1000)));
      pair_.emplace(*bus_, options);
      // A servo in shutdown (overload, overheating, ...) only recovers through a reboot.
      for (std::uint8_t id : options.ids) {
        std::uint8_t firmware = 0;
        bus_->Ping(id, &firmware);
        const std::uint8_t hardware = pair_->HardwareError(id);
        if (hardware != 0) {
          spdlog::warn("ID {} reports hardware error 0x{:02x}; rebooting it (its multi-turn "
                       "position restarts within one turn and is restored from the last reading)",
                       id, hardware);
          bus_->Reboot(id);
          rebooted_[id == config_.coil_id() ? 0 : 1] = true;
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
        bus_->Write1(id, dxl::xm430::kTorqueEnable.address, 0);
        bus_->Write1(id, dxl::xm430::kReturnDelayTime.address,
                     static_cast<std::uint8_t>(config_.return_delay_us() / 2));
      }
      const auto firmware = pair_->Configure();
      spdlog::info("servos {} and {} configured on {} at {} baud (firmware {} / {}), velocity "
                   "mode, bus watchdog {} ms",
                   config_.coil_id(), config_.release_id(), config_.device(), config_.baud(),
                   firmware[0], firmware[1], config_.bus_watchdog_ms());
      state_ = msg::ACTUATOR_INACTIVE;
      consecutive_errors_ = 0;
      // The rest position is taken once, at the first configuration (the tentacle is extended
      // when actuation starts). A reconfiguration after a fault keeps it: the servos' multi-turn
      // position survives a bus error, but not a reboot, which the log then says.
      return true;
    } catch (const std::exception& error) {
      if (last_configure_error_ != error.what()) {
        spdlog::error("cannot configure the servo bus: {}", error.what());
        last_configure_error_ = error.what();
      }
      pair_.reset();
      bus_.reset();
      state_ = state_ == msg::ACTUATOR_FAULT ? msg::ACTUATOR_FAULT : msg::ACTUATOR_UNCONFIGURED;
      return false;
    }
  }

  void Activate() {
    // Enabling torque is idempotent: a reply lost to a busy machine is tried again, as many
    // times as a bus cycle may fail in a row.
    for (std::uint32_t attempt = 1;; ++attempt) {
      try {
        pair_->EnableTorque(true);
        state_ = msg::ACTUATOR_ACTIVE;
        spdlog::info("ACTIVE: torque on");
        return;
      } catch (const dxl::BusError& error) {
        if (error.kind() != dxl::BusError::Kind::kTimeout ||
            attempt >= config_.max_consecutive_bus_errors()) {
          Fault(std::string("cannot enable torque: ") + error.what());
          return;
        }
        spdlog::warn("enabling torque, attempt {} of {}: {}", attempt,
                     config_.max_consecutive_bus_errors(), error.what());
      } catch (const std::exception& error) {
        Fault(std::string("cannot enable torque: ") + error.what());
        return;
      }
    }
  }

  void Fault(const std::string& why) {
    spdlog::error("FAULT: {}; torque off, retrying in {} s", why, config_.reconnect_period_s());
    if (pair_) pair_->SafeStop();
    pair_.reset();
    bus_.reset();
    state_ = msg::ACTUATOR_FAULT;
    last_configure_error_.clear();
    PublishIdle();
  }

  // The newest command through the gate (stale, lost control, travel stops).
  struct Gated {
    tentacle::actuation::GateOutput out;
    tentacle::actuation::Command command;
    std::uint64_t command_count = 0;
    double now_s = 0.0;
  };
  Gated Gate() {
    Gated g;
    {
      std::lock_guard<std::mutex> lock(command_mutex_);
      g.command = command_;
      g.command_count = command_count_;
      cycled_command_ = command_count_;
    }
    tentacle::actuation::GateInput in;
    in.now_s = g.now_s = MonoS();
    in.command = g.command;
    in.control_alive = command_reader_->alive_writers() > 0;
    in.active = state_ == msg::ACTUATOR_ACTIVE;
    in.rotation_deg = rest_known_ ? rotation_deg_ : 0.0;
    g.out = gate_.Update(in);
    return g;
  }

  // The first bus write carrying a command: EMG sample (its frame read by sensing) -> goal on
  // the bus.
  // Notes when this goal (of this command, or this stop) first reached the bus. Fresh commands
  // go out between the 500 Hz cycles, so one motor-state sample may follow several; it reports
  // the first of those of its own kind, moving or stopped (the write time and the command's
  // origin, the EMG sample): a motion's first goal is then never hidden behind the next one, nor
  // behind the zero command before it (the session's response trials), and the session
  // measures the same interval as the metric.
  void RecordLatency(const Gated& g, std::int64_t write_time) {
    if (g.command_count == last_written_command_ && g.out.servo_goal_rad_s == last_written_goal_ &&
        g.out.reason == last_written_reason_) {
      return;
    }
    last_written_command_ = g.command_count;
    last_written_goal_ = g.out.servo_goal_rad_s;
    last_written_reason_ = g.out.reason;
    const bool moving = g.out.reason == StopReason::kNone;
    if (moving) {
      bus_metric_.Record(static_cast<double>(write_time - g.command.origin_time_ns) / 1e3);
    }
    Report& report = reports_[moving ? 1 : 0];
    if (!report.pending) {
      report.pending = true;
      report.write_time_ns = write_time;
      report.origin_ns = moving ? g.command.origin_time_ns : 0;
    }
  }

  void WriteFreshGoal() {
    {
      std::lock_guard<std::mutex> lock(command_mutex_);
      if (command_count_ == cycled_command_) return;  // a wake-up without a new command
      if (state_ != msg::ACTUATOR_ACTIVE) {
        // Not powered: nothing to write, but the command is taken, or the wait for the next
        // one would return at once and this real-time thread spin until the slot.
        cycled_command_ = command_count_;
        return;
      }
    }
    const Gated g = Gate();
    const std::int64_t write_time = transport::RealtimeNs();
    try {
      pair_->WriteGoals(g.out.servo_goal_rad_s);
    } catch (const dxl::BusError& error) {
      OnBusError(error, g.now_s);
      return;
    }
    RecordLatency(g, write_time);
  }

  // A failed bus exchange: a lost device is a FAULT at once; timeouts only when they go on for
  // max_consecutive_bus_errors cycles and bus_fault_after_ms.
  void OnBusError(const dxl::BusError& error, double now_s) {
    if (consecutive_errors_++ == 0) first_error_s_ = now_s;
    const double failing_ms = (MonoS() - first_error_s_) * 1000.0;
    if (error.kind() == dxl::BusError::Kind::kSerial ||
        (consecutive_errors_ >= config_.max_consecutive_bus_errors() &&
         failing_ms >= config_.bus_fault_after_ms())) {
      Fault(error.what() + (consecutive_errors_ > 1
                                ? fmt::format(" ({} failed cycles in {:.0f} ms)",
                                              consecutive_errors_, failing_ms)
                                : std::string()));
    } else if (consecutive_errors_ <= config_.max_consecutive_bus_errors()) {
      spdlog::warn("bus error {} ({} allowed, and {} ms): {}", consecutive_errors_,
                   config_.max_consecutive_bus_errors(), config_.bus_fault_after_ms(),
                   error.what());
    }
  }

  void Cycle() {
    const Gated g = Gate();
    const auto& out = g.out;
    const std::int64_t write_time = transport::RealtimeNs();
    std::array<dxl::ServoState, 2> states{};
    bool healthy = true;
    try {
      healthy = pair_->Cycle(out.servo_goal_rad_s, states);
      consecutive_errors_ = 0;
    } catch (const dxl::BusError& error) {
      OnBusError(error, g.now_s);
      return;
    }
    const std::int64_t bus_time = transport::RealtimeNs();
    Unwrap(states);
    if (!rest_known_) {
      // The tentacle is fully extended when actuation starts (docs/actuation.md): that is rest.
      rest_rad_ = {states[0].position_rad, states[1].position_rad};
      rest_known_ = true;
    }
    rotation_deg_ = (states[0].position_rad - rest_rad_[0]) * config_.coil_servo_sign() * kRadToDeg;
    RecordLatency(g, write_time);
    const Report report = reports_[out.reason == StopReason::kNone ? 1 : 0];
    for (Report& r : reports_) r.pending = false;  // this sample reports the window
    if (!healthy) {
      std::string detail;
      for (const auto& s : states) {
        if ((s.error & dxl::kAlertBit) != 0) {
          detail += " ID " + std::to_string(s.id) + ": " + dxl::DescribeStatus(s.error);
        }
      }
      Fault("hardware alert from the servos:" + detail);
      return;
    }
    SlowRead(states);
    const std::int64_t origin = report.origin_ns;
    for (std::size_t i = 0; i < 2; ++i) {
      msg::MotorState& m = samples_[i];
      m.motor_id(states[i].id);
      m.lifecycle(state_);
      m.torque_enabled(state_ == msg::ACTUATOR_ACTIVE);
      m.position_rad(states[i].position_rad - rest_rad_[i]);
      m.velocity_rad_s(static_cast<float>(states[i].velocity_rad_s));
      m.goal_velocity_rad_s(static_cast<float>(out.servo_goal_rad_s[i]));
      m.current_ma(static_cast<float>(states[i].current_ma));
      m.bus_time_ns(bus_time);
      m.goal_write_time_ns(report.write_time_ns);
      // Each servo turns by its sign times the coiling: both report the same rotation.
      const int sign = i == 0 ? config_.coil_servo_sign() : config_.release_servo_sign();
      m.rotation_deg(static_cast<float>((states[i].position_rad - rest_rad_[i]) * sign * kRadToDeg));
      m.stop_reason(static_cast<std::uint8_t>(out.reason));
      state_writer_->Write(m, origin);
    }
  }

  // A rebooted servo's Present Position restarts within one turn (0..360 deg), which would put
  // the rest position, the coiling stop and the extension stop off by whole turns. The shaft
  // barely moves while a servo is shut down, so the whole turns that bring the reading nearest
  // the last one before the reboot are added back (right while it moved less than half a turn).
  void Unwrap(std::array<dxl::ServoState, 2>& states) {
    constexpr double kTurn = 2.0 * 3.14159265358979323846;
    for (std::size_t i = 0; i < 2; ++i) {
      double position = states[i].position_rad + turn_offset_rad_[i];
      if (rebooted_[i] && rest_known_) {
        const double turns = std::round((last_position_rad_[i] - position) / kTurn);
        turn_offset_rad_[i] += turns * kTurn;
        position += turns * kTurn;
        spdlog::warn("ID {}: multi-turn position restored after the reboot ({:+.0f} turn(s); "
                     "{:.1f} deg from the last reading before it)",
                     states[i].id, turns, (position - last_position_rad_[i]) * kRadToDeg);
      }
      rebooted_[i] = false;
      states[i].position_rad = position;
      last_position_rad_[i] = position;
    }
  }

  void SlowRead(const std::array<dxl::ServoState, 2>& states) {
    const auto now = std::chrono::steady_clock::now();
    if (now < next_slow_read_) return;
    next_slow_read_ = now + std::chrono::milliseconds(
                                static_cast<int>(config_.slow_read_period_s() * 1000 / 2));
    // One servo per slow read, alternating: keeps the bus cycle short.
    const std::size_t i = slow_index_++ % 2;
    try {
      std::uint8_t block[3];
      bus_->Read(states[i].id, dxl::xm430::kPresentInputVoltage.address, 3, block);
      samples_[i].input_voltage_v(static_cast<float>(dxl::xm430::VoltageV(dxl::GetU16(block))));
      samples_[i].temperature_c(block[2]);
      samples_[i].hardware_error(pair_->HardwareError(states[i].id));
      // A stall of this process longer than the bus watchdog stopped the servo, which now
      // ignores every goal until the watchdog is cleared, silently: goals go out by Sync Write,
      // which has no reply. This process is running again, so re-arm it; the command gate still
      // lets only fresh commands through.
      if (config_.bus_watchdog_ms() > 0 && pair_->WatchdogTripped(states[i].id)) {
        spdlog::warn("ID {}: the bus watchdog tripped (no instruction for over {} ms); re-armed",
                     states[i].id, config_.bus_watchdog_ms());
        pair_->ClearWatchdog();
      }
    } catch (const dxl::BusError& error) {
      spdlog::warn("slow read of ID {}: {}", states[i].id, error.what());
    }
  }

  void PublishIdle() {
    for (std::size_t i = 0; i < 2; ++i) {
      msg::MotorState& m = samples_[i];
      m.motor_id(static_cast<std::uint8_t>(i == 0 ? config_.coil_id() : config_.release_id()));
      m.lifecycle(state_);
      m.torque_enabled(false);
      m.goal_velocity_rad_s(0.0F);
      m.stop_reason(static_cast<std::uint8_t>(StopReason::kNotActive));
      state_writer_->Write(m);
    }
  }

  void Shutdown() {
    if (pair_) {
      pair_->SafeStop();
      spdlog::info("torque off; stopped");
    }
    state_ = pair_ ? msg::ACTUATOR_INACTIVE : msg::ACTUATOR_UNCONFIGURED;
    PublishIdle();
  }

  tentacle::app::App& app_;
  tentacle::config::ActuationServiceConfig config_;
  transport::Node& node_;
  CommandGate gate_;
  transport::LatencyMetric& bus_metric_;
  transport::LatencyMetric& cycle_metric_;
  std::unique_ptr<transport::Writer<msg::MotorState>> state_writer_;
  std::unique_ptr<transport::Reader<msg::VelocityCommand>> command_reader_;
  std::mutex command_mutex_;
  std::condition_variable command_arrived_;
  tentacle::actuation::Command command_;
  std::uint64_t command_count_ = 0;
  std::uint64_t cycled_command_ = 0;  // command_count_ as the last cycle took it
  std::uint64_t last_written_command_ = 0;
  std::array<double, 2> last_written_goal_{0.0, 0.0};
  StopReason last_written_reason_ = StopReason::kNoCommand;
  // The first stop [0] and the first moving goal [1] written since the last motor-state sample;
  // the next sample reports the one of its kind.
  struct Report {
    bool pending = false;
    std::int64_t write_time_ns = 0;
    std::int64_t origin_ns = 0;
  };
  std::array<Report, 2> reports_{};
  std::optional<dxl::Bus> bus_;
  std::optional<dxl::Xm430Pair> pair_;
  msg::ActuatorLifecycle state_ = msg::ACTUATOR_UNCONFIGURED;
  std::optional<msg::ActuatorLifecycle> reported_state_;
  std::uint32_t consecutive_errors_ = 0;
  double first_error_s_ = 0.0;  // when the current run of failed cycles began
  std::string last_configure_error_;
  bool rest_known_ = false;
  std::array<double, 2> rest_rad_{0.0, 0.0};
  std::array<double, 2> turn_offset_rad_{0.0, 0.0};   // whole turns a reboot took away
  std::array<double, 2> last_position_rad_{0.0, 0.0};  // the newest reading, offset applied
  std::array<bool, 2> rebooted_{false, false};
  double rotation_deg_ = 0.0;
  std::array<msg::MotorState, 2> samples_;
  std::chrono::steady_clock::time_point next_slow_read_{};
  std::size_t slow_index_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-actuation",
                         "Drives the two cable servos in velocity mode from the velocity command.");
  std::string device;
  app.flags().AddString("device", "serial port of the device (overrides the config's device)",
                        &device);
  app.UseRealtime(70, /*has_loop=*/true);  // docs/realtime.md
  if (auto code = app.Parse(argc, argv)) return *code;
  tentacle::config::ActuationServiceConfig config;
  try {
    if (!app.config_path().empty()) tentacle::config::LoadTextFile(app.config_path(), config);
    if (!device.empty()) config.set_device(device);
    const std::string problem = CheckConfig(config);
    if (!problem.empty()) {
      throw tentacle::config::ConfigError(
          (app.config_path().empty() ? std::string("defaults") : app.config_path()) + ": " +
          problem);
    }
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return 2;
  }
  try {
    transport::Node node(app.NodeOptions());
    ActuationService service(app, config, node);
    service.Run();
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return 1;
  }
  return 0;
}
