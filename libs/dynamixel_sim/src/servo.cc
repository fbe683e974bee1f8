// Firmware of one simulated XM430-W210.
#include "tentacle/dynamixel_sim/servo.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace tentacle::dynamixel_sim {

namespace xm = dynamixel::xm430;
using dynamixel::StatusError;

namespace {

constexpr std::int64_t kPulsesPerTurn = 4096;
// Profile Acceleration(108) unit: 214.577 rev/min^2.
constexpr double kRadS2PerAccelUnit = 214.577 * 2.0 * xm::kPi / 3600.0;
// Proportional gain from position error to velocity in the position modes, 1/s: the position
// modes are only modelled well enough to hold a pose (the tentacle runs in velocity mode).
constexpr double kPositionGain_1_s = 20.0;
constexpr std::int64_t kNsPerWatchdogUnit = 20'000'000;

std::int64_t Mod(std::int64_t a, std::int64_t m) {
  const std::int64_t r = a % m;
  return r < 0 ? r + m : r;
}

bool Covers(std::uint16_t address, std::size_t size, const xm::Entry& entry) {
  return address <= entry.address && entry.address + entry.size <= address + size;
}

std::int32_t Round32(double v) {
  const double clamped = std::clamp(v, -2147483648.0, 2147483647.0);
  return static_cast<std::int32_t>(std::lround(clamped));
}

bool IsPositionMode(std::int32_t mode) {
  return mode == xm::kPositionMode || mode == xm::kExtendedPositionMode ||
         mode == xm::kCurrentBasedPositionMode;
}

}  // namespace

Servo::Servo(const ServoConfig& config) : config_(config) {
  memory_.LoadDefaults(config.id, config.firmware, config.baud_code);
  ResetPositionWithinTurn();
  memory_.Set(xm::kPresentPosition, static_cast<std::int32_t>(-origin_pulses_));
}

std::uint8_t Servo::firmware() const {
  return static_cast<std::uint8_t>(memory_.Get(xm::kFirmwareVersion));
}

std::uint8_t Servo::status_return_level() const {
  return static_cast<std::uint8_t>(memory_.Get(xm::kStatusReturnLevel));
}

std::int64_t Servo::return_delay_ns() const {
  return static_cast<std::int64_t>(memory_.Get(xm::kReturnDelayTime)) * 2000;
}

int Servo::baud() const {
  return xm::BaudOfCode(static_cast<std::uint8_t>(memory_.Get(xm::kBaudRate)));
}

bool Servo::torque_enabled() const { return memory_.Get(xm::kTorqueEnable) != 0; }

std::uint8_t Servo::hardware_error() const {
  return static_cast<std::uint8_t>(memory_.Get(xm::kHardwareErrorStatus));
}

bool Servo::watchdog_error() const { return memory_.Get(xm::kBusWatchdog) == 0xFF; }

WriteContext Servo::Context() const { return {torque_enabled(), watchdog_error()}; }

void Servo::NoteInstruction(std::int64_t now_ns) { last_instruction_ns_ = now_ns; }

void Servo::ResetPositionWithinTurn() {
  origin_pulses_ =
      position_pulses_ - Mod(position_pulses_ + config_.rest_encoder_pulses, kPulsesPerTurn);
}

StatusError Servo::Read(std::uint16_t address, std::size_t length, std::uint8_t* out) const {
  const StatusError error = memory_.CheckRead(address, length);
  if (error == StatusError::kNone) memory_.Read(address, length, out);
  return error;
}

StatusError Servo::Write(std::uint16_t address, const std::uint8_t* data, std::size_t size) {
  const StatusError error = memory_.CheckWrite(address, data, size, Context());
  if (error != StatusError::kNone) return error;
  if (Covers(address, size, xm::kTorqueEnable) && data[xm::kTorqueEnable.address - address] != 0 &&
      (hardware_error() & memory_.Get(xm::kShutdown)) != 0) {
    // Shut down: only a reboot gives the torque back.
    return StatusError::kResultFail;
  }
  const bool torque_was_on = torque_enabled();
  memory_.Apply(address, data, size);
  AfterWrite(address, size, torque_was_on);
  return StatusError::kNone;
}

void Servo::AfterWrite(std::uint16_t address, std::size_t size, bool torque_was_on) {
  if (Covers(address, size, xm::kOperatingMode)) {
    // The manual: a mode change resets the profile and the goals of the other modes.
    memory_.Set(xm::kProfileVelocity, 0);
    memory_.Set(xm::kProfileAcceleration, 0);
    memory_.Set(xm::kGoalPwm, memory_.Get(xm::kPwmLimit));
    memory_.Set(xm::kGoalCurrent, memory_.Get(xm::kCurrentLimit));
    memory_.Set(xm::kVelocityIGain, 1920);
    memory_.Set(xm::kVelocityPGain, 100);
    memory_.Set(extra::kPositionPGain, 800);
    memory_.Set(extra::kPositionIGain, 0);
    memory_.Set(extra::kPositionDGain, 0);
    trajectory_rad_s_ = 0.0;
    if (IsPositionMode(memory_.Get(xm::kOperatingMode))) ResetPositionWithinTurn();
  }
  if (Covers(address, size, xm::kDriveMode)) ResetPositionWithinTurn();
  if (Covers(address, size, xm::kTorqueEnable)) {
    const bool on = torque_enabled();
    if (on && !torque_was_on) {
      trajectory_rad_s_ = 0.0;
      if (IsPositionMode(memory_.Get(xm::kOperatingMode))) {
        if (memory_.Get(xm::kOperatingMode) == xm::kPositionMode) ResetPositionWithinTurn();
        // Hold where it is rather than jump to a stale goal.
        memory_.Set(xm::kGoalPosition, static_cast<std::int32_t>(position_pulses_ - origin_pulses_ +
                                                                 memory_.Get(xm::kHomingOffset)));
      }
    }
    if (!on) trajectory_rad_s_ = 0.0;
  }
}

StatusError Servo::RegWrite(std::uint16_t address, const std::uint8_t* data, std::size_t size) {
  const StatusError error = memory_.CheckWrite(address, data, size, Context());
  if (error != StatusError::kNone) return error;
  registered_ = true;
  registered_address_ = address;
  registered_size_ = size;
  std::memcpy(registered_data_.data(), data, size);
  memory_.Set(xm::kRegisteredInstruction, 1);
  return StatusError::kNone;
}

StatusError Servo::Action() {
  if (!registered_) return StatusError::kInstructionError;
  registered_ = false;
  memory_.Set(xm::kRegisteredInstruction, 0);
  return Write(registered_address_, registered_data_.data(), registered_size_);
}

void Servo::Reboot() {
  memory_.LoadRamDefaults();
  trajectory_rad_s_ = 0.0;
  overload_s_ = 0.0;
  registered_ = false;
  ResetPositionWithinTurn();
}

StatusError Servo::CheckFactoryReset(std::uint8_t option) const {
  if (option != 0xFF && option != 0x01 && option != 0x02) return StatusError::kDataRangeError;
  if (torque_enabled()) return StatusError::kAccessError;
  return StatusError::kNone;
}

void Servo::FactoryReset(std::uint8_t option) {
  const auto id = static_cast<std::uint8_t>(option == 0xFF ? 1 : memory_.Get(xm::kId));
  const auto baud = static_cast<std::uint8_t>(option == 0x02 ? memory_.Get(xm::kBaudRate) : 1);
  memory_.LoadDefaults(id, firmware(), baud);
  Reboot();
}

StatusError Servo::ClearMultiTurn() {
  if (memory_.Get(xm::kMoving) != 0) return StatusError::kResultFail;
  ResetPositionWithinTurn();
  return StatusError::kNone;
}

plant::MotorInput Servo::MotorCommand() const {
  plant::MotorInput input;
  input.torque_enabled = torque_enabled();
  const double sign = (memory_.Get(xm::kDriveMode) & 1) != 0 ? -1.0 : 1.0;
  input.velocity_target_rad_s = sign * trajectory_rad_s_;
  input.current_limit_ma = memory_.Get(xm::kCurrentLimit) * xm::kMaPerCurrentUnit;
  return input;
}

void Servo::Tick(const plant::MotorOutput& motor, double supply_voltage_v, double dt_s,
                 std::int64_t now_ns) {
  watchdog_tripped_ = false;
  shut_down_ = false;
  const double sign = (memory_.Get(xm::kDriveMode) & 1) != 0 ? -1.0 : 1.0;
  position_pulses_ = std::llround(sign * motor.position_rad / xm::kRadPerPositionUnit);
  const std::int64_t present_position =
      position_pulses_ - origin_pulses_ + memory_.Get(xm::kHomingOffset);
  const std::int32_t present_velocity =
      Round32(sign * motor.velocity_rad_s / xm::kRadSPerVelocityUnit);

  // Hardware errors, latched until a reboot.
  std::uint8_t hardware = hardware_error();
  const double limit_ma =
      std::min(motor.stall_current_ma, memory_.Get(xm::kCurrentLimit) * xm::kMaPerCurrentUnit);
  if (torque_enabled() &&
      std::abs(motor.current_ma) >= config_.overload_current_fraction * limit_ma) {
    overload_s_ += dt_s;
  } else {
    overload_s_ = std::max(0.0, overload_s_ - 0.5 * dt_s);
  }
  if (overload_s_ >= config_.overload_time_s) hardware |= xm::kOverloadError;
  const std::int32_t temperature = Round32(motor.temperature_c);
  if (temperature > memory_.Get(xm::kTemperatureLimit)) hardware |= xm::kOverheatingError;
  const std::int32_t voltage = Round32(supply_voltage_v * 10.0);
  if (voltage > memory_.Get(xm::kMaxVoltageLimit) || voltage < memory_.Get(xm::kMinVoltageLimit)) {
    hardware |= xm::kInputVoltageError;
  }
  memory_.Set(xm::kHardwareErrorStatus, hardware);
  if ((hardware & memory_.Get(xm::kShutdown)) != 0 && torque_enabled()) {
    memory_.Set(xm::kTorqueEnable, 0);
    trajectory_rad_s_ = 0.0;
    shut_down_ = true;
  }

  // Bus watchdog: only watches while the torque is on.
  const std::int32_t watchdog = memory_.Get(xm::kBusWatchdog);
  if (torque_enabled() && watchdog >= 1 && watchdog <= 127 &&
      now_ns - last_instruction_ns_ > watchdog * kNsPerWatchdogUnit) {
    memory_.Set(xm::kBusWatchdog, 0xFF);
    memory_.Set(xm::kGoalVelocity, 0);
    trajectory_rad_s_ = 0.0;  // the profile is applied as 0: stop now
    watchdog_tripped_ = true;
  }

  // Velocity profile towards the goal of the mode.
  const std::int32_t mode = memory_.Get(xm::kOperatingMode);
  const std::int32_t velocity_limit = memory_.Get(xm::kVelocityLimit);
  double target_rad_s = 0.0;
  if (torque_enabled()) {
    if (mode == xm::kVelocityMode) {
      target_rad_s = xm::VelocityRadS(memory_.Get(xm::kGoalVelocity));
    } else if (IsPositionMode(mode)) {
      const std::int32_t profile_velocity = memory_.Get(xm::kProfileVelocity);
      const std::int32_t cap_raw =
          profile_velocity > 0 ? std::min(profile_velocity, velocity_limit) : velocity_limit;
      const double error_rad =
          static_cast<double>(memory_.Get(xm::kGoalPosition) - present_position) *
          xm::kRadPerPositionUnit;
      const double cap_rad_s = xm::VelocityRadS(cap_raw);
      target_rad_s = std::clamp(kPositionGain_1_s * error_rad, -cap_rad_s, cap_rad_s);
    }
    const std::int32_t acceleration = memory_.Get(xm::kProfileAcceleration);
    if (acceleration == 0) {
      trajectory_rad_s_ = target_rad_s;
    } else {
      const double step = acceleration * kRadS2PerAccelUnit * dt_s;
      trajectory_rad_s_ += std::clamp(target_rad_s - trajectory_rad_s_, -step, step);
    }
  } else {
    trajectory_rad_s_ = 0.0;
  }

  // Present values.
  memory_.Set(xm::kPresentPosition, static_cast<std::int32_t>(present_position));
  memory_.Set(xm::kPresentVelocity, present_velocity);
  memory_.Set(xm::kPresentCurrent,
              std::clamp(Round32(sign * motor.current_ma / xm::kMaPerCurrentUnit), -32768, 32767));
  memory_.Set(xm::kPresentPwm, std::clamp(Round32(sign * motor.pwm_fraction * 885.0), -885, 885));
  memory_.Set(xm::kVelocityTrajectory, Round32(trajectory_rad_s_ / xm::kRadSPerVelocityUnit));
  memory_.Set(xm::kPositionTrajectory, static_cast<std::int32_t>(present_position));
  memory_.Set(xm::kPresentInputVoltage, voltage);
  memory_.Set(xm::kPresentTemperature, std::clamp(temperature, 0, 255));
  const bool moving = std::abs(present_velocity) > memory_.Get(xm::kMovingThreshold);
  memory_.Set(xm::kMoving, moving ? 1 : 0);
  const bool profiling = std::abs(trajectory_rad_s_ - target_rad_s) > 1e-9;
  memory_.Set(xm::kMovingStatus, profiling ? 0x02 : 0x00);
  memory_.Set(xm::kRealtimeTick, static_cast<std::int32_t>((now_ns / 1'000'000) % 32768));
}

}  // namespace tentacle::dynamixel_sim
