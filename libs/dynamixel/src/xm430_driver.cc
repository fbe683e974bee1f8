// XM430 pair in velocity mode.
#include "tentacle/dynamixel/xm430_driver.h"

#include <algorithm>

#include "tentacle/dynamixel/control_table.h"

namespace tentacle::dynamixel {

Xm430Pair::Xm430Pair(Bus& bus, Xm430Options options) : bus_(bus), options_(options) {}

std::array<std::uint8_t, 2> Xm430Pair::Configure() {
  std::array<std::uint8_t, 2> firmware{};
  for (std::size_t i = 0; i < 2; ++i) {
    const std::uint8_t id = options_.ids[i];
    const std::uint16_t model = bus_.Ping(id, &firmware[i]);
    if (model != xm430::kModelNumber) {
      throw BusError(BusError::Kind::kProtocol, id,
                     "ID " + std::to_string(id) + " is model " + std::to_string(model) +
                         ", not an XM430-W210 (1030)");
    }
    // EEPROM writes need torque off; a watchdog trip from an earlier session must be cleared.
    bus_.Write1(id, xm430::kTorqueEnable.address, 0);
    bus_.Write1(id, xm430::kBusWatchdog.address, 0);
    bus_.Write1(id, xm430::kOperatingMode.address, xm430::kVelocityMode);
    bus_.Write4(id, xm430::kVelocityLimit.address, options_.velocity_limit_raw);
    bus_.Write4(id, xm430::kProfileAcceleration.address, options_.profile_acceleration_raw);
    bus_.Write4(id, xm430::kGoalVelocity.address, 0);
    bus_.Write1(id, xm430::kBusWatchdog.address, options_.bus_watchdog_units);
  }
  return firmware;
}

void Xm430Pair::EnableTorque(bool on) {
  for (std::uint8_t id : options_.ids) {
    if (on) bus_.Write4(id, xm430::kGoalVelocity.address, 0);
    bus_.Write1(id, xm430::kTorqueEnable.address, on ? 1 : 0);
  }
}

double Xm430Pair::velocity_limit_rad_s() const {
  return xm430::VelocityRadS(options_.velocity_limit_raw);
}

void Xm430Pair::WriteGoals(const std::array<double, 2>& goal_rad_s) {
  std::uint8_t data[8];
  for (std::size_t i = 0; i < 2; ++i) {
    const std::int32_t raw = std::clamp(xm430::VelocityRaw(goal_rad_s[i]),
                                        -options_.velocity_limit_raw, options_.velocity_limit_raw);
    PutU32(data + 4 * i, static_cast<std::uint32_t>(raw));
  }
  bus_.SyncWrite(xm430::kGoalVelocity.address, 4, options_.ids.data(), data, 2);
}

bool Xm430Pair::Cycle(const std::array<double, 2>& goal_rad_s, std::array<ServoState, 2>& states) {
  WriteGoals(goal_rad_s);
  return ReadStates(states);
}

bool Xm430Pair::ReadStates(std::array<ServoState, 2>& states) {
  std::uint8_t block[2 * xm430::kStateBlockSize];
  std::uint8_t errors[2];
  if (options_.fast_sync_read) {
    bus_.FastSyncRead(xm430::kStateBlockAddress, xm430::kStateBlockSize, options_.ids.data(), 2,
                      block, errors);
  } else {
    bus_.SyncRead(xm430::kStateBlockAddress, xm430::kStateBlockSize, options_.ids.data(), 2, block,
                  errors);
  }
  bool healthy = true;
  for (std::size_t i = 0; i < 2; ++i) {
    const std::uint8_t* p = block + i * xm430::kStateBlockSize;
    states[i].id = options_.ids[i];
    states[i].error = errors[i];
    if ((errors[i] & 0x7F) == 0) {
      states[i].current_ma = xm430::CurrentMa(static_cast<std::int16_t>(GetU16(p)));
      states[i].velocity_rad_s = xm430::VelocityRadS(static_cast<std::int32_t>(GetU32(p + 2)));
      states[i].position_rad = xm430::PositionRad(static_cast<std::int32_t>(GetU32(p + 6)));
    }
    if ((errors[i] & kAlertBit) != 0 || (errors[i] & 0x7F) != 0) healthy = false;
  }
  return healthy;
}

std::uint8_t Xm430Pair::HardwareError(std::uint8_t id) {
  std::uint8_t value = 0;
  bus_.Read(id, xm430::kHardwareErrorStatus.address, 1, &value);
  return value;
}

bool Xm430Pair::WatchdogTripped(std::uint8_t id) {
  std::uint8_t value = 0;
  bus_.Read(id, xm430::kBusWatchdog.address, 1, &value);
  return value == 0xFF;  // -1
}

void Xm430Pair::ClearWatchdog() {
  for (std::uint8_t id : options_.ids) {
    bus_.Write1(id, xm430::kBusWatchdog.address, 0);
    bus_.Write1(id, xm430::kBusWatchdog.address, options_.bus_watchdog_units);
  }
}

void Xm430Pair::SafeStop() noexcept {
  for (std::uint8_t id : options_.ids) {
    try {
      bus_.Write4(id, xm430::kGoalVelocity.address, 0);
    } catch (...) {
      // The next write is what matters: torque off.
    }
    try {
      bus_.Write1(id, xm430::kTorqueEnable.address, 0);
    } catch (...) {
      // Nothing more can be done from here; the bus watchdog stops the servo.
    }
  }
}

}  // namespace tentacle::dynamixel
