// The XM430-W210-R pair behind the ServoPair seam.
#include "tentacle/dynamixel/xm430_servo_pair.h"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "tentacle/dynamixel/control_table.h"

namespace tentacle::dynamixel {
namespace {

using actuation::ServoError;

ServoError::Kind KindOf(BusError::Kind kind) {
  switch (kind) {
    case BusError::Kind::kTimeout:
      return ServoError::Kind::kTimeout;
    case BusError::Kind::kStatus:
    case BusError::Kind::kProtocol:
      return ServoError::Kind::kBadReply;
    case BusError::Kind::kSerial:
      return ServoError::Kind::kDeviceLost;
  }
  return ServoError::Kind::kBadReply;
}

// Runs one bus exchange, turning a BusError into the seam's ServoError (nothing on success).
template <typename F>
auto Exchange(F&& exchange) -> decltype(exchange()) {
  try {
    return exchange();
  } catch (const BusError& error) {
    throw ServoError(KindOf(error.kind()), error.what());
  }
}

}  // namespace

std::string Xm430ServoPairConfig::Validate() const {
  if (device.empty()) return "device: empty";
  if (xm430::CodeOfBaud(baud) < 0) {
    return "baud: " + std::to_string(baud) + " is not a Dynamixel baud rate";
  }
  if (ids[0] > kMaxId || ids[1] > kMaxId || ids[0] == ids[1]) {
    return "coil_id/release_id: two different IDs in 0..252 are needed";
  }
  if (!(reply_timeout_ms > 0 && reply_timeout_ms < 100))
    return "reply_timeout_ms: outside (0, 100)";
  if (bus_watchdog_ms > 127 * 20 || bus_watchdog_ms % 20 != 0) {
    return "bus_watchdog_ms: a multiple of 20 up to 2540";
  }
  if (!(velocity_limit_rad_s > 0) || xm430::VelocityRaw(velocity_limit_rad_s) > 1023) {
    return "velocity_limit_rad_s: must be in (0, 24.5]";
  }
  if (!(profile_acceleration_rad_s2 >= 0) || profile_acceleration_rad_s2 > 12000) {
    return "profile_acceleration_rad_s2: outside [0, 12000]";
  }
  if (return_delay_us > 508 || return_delay_us % 2 != 0) {
    return "return_delay_us: an even number up to 508";
  }
  return {};
}

Xm430ServoPair::Xm430ServoPair(Xm430ServoPairConfig config) : config_(std::move(config)) {
  const std::string problem = config_.Validate();
  if (!problem.empty()) throw std::invalid_argument(problem);
  options_.ids = config_.ids;
  options_.bus_watchdog_units = static_cast<std::uint8_t>(config_.bus_watchdog_ms / 20);
  options_.velocity_limit_raw = xm430::VelocityRaw(config_.velocity_limit_rad_s);
  options_.fast_sync_read = config_.fast_sync_read;
  // Profile Acceleration unit: 214.577 rev/min^2 = 0.37453 rad/s^2.
  options_.profile_acceleration_raw = static_cast<std::int32_t>(
      std::lround(config_.profile_acceleration_rad_s2 / (214.577 * 2 * 3.14159265358979 / 3600)));
}

Xm430ServoPair::~Xm430ServoPair() { Release(); }

actuation::ServoConfigureReport Xm430ServoPair::Configure() {
  Release();
  actuation::ServoConfigureReport report;
  try {
    if (config_.prepare_device) config_.prepare_device(config_.device);
    bus_.emplace(serial::SerialPort(config_.device, config_.baud),
                 std::chrono::microseconds(static_cast<int>(config_.reply_timeout_ms * 1000)));
    pair_.emplace(*bus_, options_);
    // A servo in shutdown (overload, overheating, ...) only recovers through a reboot.
    for (std::size_t i = 0; i < 2; ++i) {
      const std::uint8_t id = config_.ids[i];
      std::uint8_t firmware = 0;
      Exchange([&] { return bus_->Ping(id, &firmware); });
      const std::uint8_t hardware = Exchange([&] { return pair_->HardwareError(id); });
      if (hardware != 0) {
        Exchange([&] { bus_->Reboot(id); });
        // Kept until a Configure() succeeds: a failure after the reboot must not lose it.
        rebooted_[i] = true;
        reboot_error_[i] = hardware;
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
      Exchange([&] { bus_->Write1(id, xm430::kTorqueEnable.address, 0); });
      Exchange([&] {
        bus_->Write1(id, xm430::kReturnDelayTime.address,
                     static_cast<std::uint8_t>(config_.return_delay_us / 2));
      });
    }
    const auto firmware = Exchange([&] { return pair_->Configure(); });
    report.description = "on " + config_.device + " at " + std::to_string(config_.baud) +
                         " baud (firmware " + std::to_string(firmware[0]) + " / " +
                         std::to_string(firmware[1]) + "), velocity mode, bus watchdog " +
                         std::to_string(config_.bus_watchdog_ms) + " ms";
    report.rebooted = rebooted_;
    report.hardware_error = reboot_error_;
    rebooted_ = {false, false};
  } catch (...) {
    Release();
    throw;
  }
  return report;
}

void Xm430ServoPair::Activate() {
  Exchange([&] { pair_->EnableTorque(true); });
}

void Xm430ServoPair::Deactivate() noexcept {
  if (pair_) pair_->SafeStop();
}

void Xm430ServoPair::Release() noexcept {
  pair_.reset();
  bus_.reset();
}

void Xm430ServoPair::Write(const std::array<double, 2>& goal_rad_s) {
  Exchange([&] { pair_->WriteGoals(goal_rad_s); });
}

bool Xm430ServoPair::Read(std::array<actuation::ServoReading, 2>& readings) {
  states_ = {};
  const bool healthy = Exchange([&] { return pair_->ReadStates(states_); });
  for (std::size_t i = 0; i < 2; ++i) {
    readings[i].id = states_[i].id;
    readings[i].position_rad = states_[i].position_rad;
    readings[i].velocity_rad_s = states_[i].velocity_rad_s;
    readings[i].current_ma = states_[i].current_ma;
  }
  return healthy;
}

std::string Xm430ServoPair::AlertDetail() const {
  std::string detail;
  for (const ServoState& s : states_) {
    if ((s.error & kAlertBit) != 0) {
      detail += " ID " + std::to_string(s.id) + ": " + DescribeStatus(s.error);
    }
  }
  return detail;
}

actuation::ServoHealth Xm430ServoPair::ReadHealth(std::size_t index) {
  const std::uint8_t id = config_.ids[index];
  actuation::ServoHealth health;
  std::uint8_t block[3];
  Exchange([&] { bus_->Read(id, xm430::kPresentInputVoltage.address, 3, block); });
  health.input_voltage_v = xm430::VoltageV(GetU16(block));
  health.temperature_c = block[2];
  health.hardware_error = Exchange([&] { return pair_->HardwareError(id); });
  // A tripped watchdog ignores goals silently (a Sync Write has no reply to say so).
  health.watchdog_tripped =
      config_.bus_watchdog_ms > 0 && Exchange([&] { return pair_->WatchdogTripped(id); });
  return health;
}

void Xm430ServoPair::RearmWatchdog() {
  Exchange([&] { pair_->ClearWatchdog(); });
}

}  // namespace tentacle::dynamixel
