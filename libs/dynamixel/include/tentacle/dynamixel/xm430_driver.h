// The two cable servos (XM430-W210-R) in velocity mode: configure (ping, check the model, torque
// off, velocity mode, velocity limit, bus watchdog), enable/disable torque, and one bus cycle =
// sync write of both goal velocities + sync read of current, velocity and position.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "tentacle/dynamixel/bus.h"

namespace tentacle::dynamixel {

struct ServoState {
  std::uint8_t id = 0;
  double current_ma = 0.0;
  double velocity_rad_s = 0.0;
  double position_rad = 0.0;  ///< multi-turn shaft angle since power-up / homing
  std::uint8_t error = 0;     ///< ERR byte of the last reply (alert bit included)
};

struct Xm430Options {
  std::array<std::uint8_t, 2> ids{1, 2};
  /// Bus Watchdog in 20 ms units (0 = off): the servos stop by themselves when the host goes
  /// silent for this long. 5 = 100 ms.
  std::uint8_t bus_watchdog_units = 5;
  /// Velocity Limit(44) to program, raw units of 0.229 rpm (330 = the factory default).
  std::int32_t velocity_limit_raw = 330;
  /// Profile Acceleration(108), 214.577 rev/min^2 units; 0 = step changes.
  std::int32_t profile_acceleration_raw = 0;
  /// Use Fast Sync Read (one reply packet; firmware >= 45) for the state.
  bool fast_sync_read = false;
};

class Xm430Pair {
 public:
  Xm430Pair(Bus& bus, Xm430Options options);

  /// Pings both servos (model 1030 required), turns torque off, sets velocity mode, the velocity
  /// limit, the profile and the bus watchdog. Returns the firmware versions.
  std::array<std::uint8_t, 2> Configure();
  void EnableTorque(bool on);
  /// One bus cycle: writes both goal velocities (rad/s, clamped to the velocity limit) and reads
  /// both states. Returns false when a servo reported a hardware alert (states still filled).
  bool Cycle(const std::array<double, 2>& goal_rad_s, std::array<ServoState, 2>& states);
  /// Only the state read of Cycle() (one Sync Read or Fast Sync Read).
  bool ReadStates(std::array<ServoState, 2>& states);
  /// Only the goal velocities (rad/s, clamped), one Sync Write: no reply, so the bus is free
  /// again as soon as the bytes are out.
  void WriteGoals(const std::array<double, 2>& goal_rad_s);
  /// Reads Hardware Error Status of a servo.
  std::uint8_t HardwareError(std::uint8_t id);
  /// Clears a bus-watchdog trip (Bus Watchdog = 0, then the configured value again).
  void ClearWatchdog();
  /// Whether the servo's bus watchdog has tripped (Bus Watchdog reads -1): it then ignores goal
  /// values (a Sync Write gets no reply to say so) until ClearWatchdog().
  bool WatchdogTripped(std::uint8_t id);
  /// Zero velocity and torque off on both, ignoring errors (the safe stop).
  void SafeStop() noexcept;

  double velocity_limit_rad_s() const;
  const Xm430Options& options() const { return options_; }

 private:
  Bus& bus_;
  Xm430Options options_;
};

}  // namespace tentacle::dynamixel
