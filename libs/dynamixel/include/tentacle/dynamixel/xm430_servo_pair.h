// The two XM430-W210-R cable servos behind the actuation's servo seam (ServoPair): owns the
// Dynamixel specifics, the bus on the serial port, the ping and model check, the reboot of a
// servo in shutdown, the Return Delay Time, velocity mode and limits, the bus watchdog, torque,
// the goal-only Sync Write, the state Sync Read and the slow reads. Another servo model is
// another ServoPair implementation beside this one; tentacle-actuation picks it.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "tentacle/actuation/servo_pair.h"
#include "tentacle/dynamixel/bus.h"
#include "tentacle/dynamixel/xm430_driver.h"

namespace tentacle::dynamixel {

struct Xm430ServoPairConfig {
  std::string device = "/tmp/tentacle/dxl";  ///< serial port of the bus
  int baud = 1000000;                        ///< a Dynamixel baud rate
  std::array<std::uint8_t, 2> ids{1, 2};     ///< [coiling, releasing], two different IDs
  double reply_timeout_ms = 3.0;             ///< per status packet, in (0, 100)
  /// The servos stop by themselves when the host is silent this long: a multiple of 20 up to
  /// 2540, 0 = off.
  std::uint32_t bus_watchdog_ms = 100;
  double velocity_limit_rad_s = 7.9;         ///< programmed Velocity Limit, (0, 24.5]
  double profile_acceleration_rad_s2 = 0.0;  ///< goal velocity ramp, [0, 12000]; 0 = steps
  bool fast_sync_read = false;               ///< one reply packet (firmware >= 45)
  std::uint32_t return_delay_us = 0;         ///< Return Delay Time, even, up to 508
  /// Called with `device` before every open (e.g. to lower a USB adapter's latency timer).
  std::function<void(const std::string&)> prepare_device;

  /// Empty when valid, otherwise the offending field and its range.
  std::string Validate() const;
};

class Xm430ServoPair final : public actuation::ServoPair {
 public:
  explicit Xm430ServoPair(Xm430ServoPairConfig config);  ///< throws std::invalid_argument
  ~Xm430ServoPair() override;

  std::array<std::uint8_t, 2> ids() const override { return config_.ids; }
  double watchdog_ms() const override { return config_.bus_watchdog_ms; }
  actuation::ServoConfigureReport Configure() override;
  void Activate() override;
  void Deactivate() noexcept override;
  void Release() noexcept override;
  void Write(const std::array<double, 2>& goal_rad_s) override;
  bool Read(std::array<actuation::ServoReading, 2>& readings) override;
  std::string AlertDetail() const override;
  actuation::ServoHealth ReadHealth(std::size_t index) override;
  void RearmWatchdog() override;

 private:
  Xm430ServoPairConfig config_;
  Xm430Options options_;
  std::optional<Bus> bus_;
  std::optional<Xm430Pair> pair_;
  std::array<ServoState, 2> states_{};          // the last Read()'s, for AlertDetail()
  std::array<bool, 2> rebooted_{false, false};  // since the last successful Configure()
  std::array<std::uint8_t, 2> reboot_error_{0, 0};
};

}  // namespace tentacle::dynamixel
