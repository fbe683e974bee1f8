// The seam between the actuation logic (Actuator) and the two cable servos: one servo reels its
// cable in while the other pays its out, both in velocity mode. Modelled on ros2_control's
// hardware interface: explicit lifecycle states, and what each call may do in which. Changing
// the servo model is one new file: another implementation of this interface (the XM430-W210 one
// is tentacle::dynamixel::Xm430ServoPair); nothing above it changes. No middleware, no clock.
//
// Lifecycle (the implementation's own; the Actuator drives it and adds FAULT on top):
//
//   UNCONFIGURED --Configure()--> INACTIVE --Activate()--> ACTIVE
//                                 INACTIVE <-Deactivate()- ACTIVE
//   any state --Release()--> UNCONFIGURED          (Deactivate() first: it leaves torque as is)
//
//   UNCONFIGURED  the bus is closed: only Configure(), Deactivate() (does nothing), Release().
//   INACTIVE      both servos found, recovered and programmed, torque OFF: Write() (the goal is
//                 stored, nothing moves), Read(), ReadHealth(), RearmWatchdog(), Activate(),
//                 Deactivate(), Release().
//   ACTIVE        torque ON, the servos follow Write(): everything but Configure().
//
// Indices: [0] is the coiling servo (reels the coiling cable in), [1] the releasing servo.
// Errors: every call but Deactivate() and Release() throws ServoError on a failed exchange; the
// state is then unchanged (a throwing Configure() leaves the pair UNCONFIGURED). The servos'
// own stop when the host goes silent (a bus watchdog) is expected of every implementation.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace tentacle::actuation {

class ServoError : public std::runtime_error {
 public:
  enum class Kind {
    kTimeout,     ///< a servo did not answer in time (a busy machine, a loose cable): transient
    kBadReply,    ///< a reply was broken or reported an error
    kDeviceLost,  ///< the serial device itself failed or vanished: nothing to retry on it
  };
  ServoError(Kind kind, const std::string& what) : std::runtime_error(what), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

/// One servo's fast state, read every bus cycle.
struct ServoReading {
  std::uint8_t id = 0;          ///< bus ID
  double position_rad = 0.0;    ///< multi-turn shaft angle since power-up or the last reboot, rad
  double velocity_rad_s = 0.0;  ///< present shaft velocity, rad/s
  double current_ma = 0.0;      ///< present motor current, mA
};

/// One servo's slow state, read a few times a second.
struct ServoHealth {
  double input_voltage_v = 0.0;
  double temperature_c = 0.0;
  std::uint8_t hardware_error = 0;  ///< the model's hardware error bits, 0 = none
  /// The servo's bus watchdog stopped it (the host was silent too long): it ignores goals until
  /// RearmWatchdog(). Always false when the watchdog is off.
  bool watchdog_tripped = false;
};

/// What Configure() found and did.
struct ServoConfigureReport {
  /// The servo reported a hardware error (shutdown) and was rebooted to recover, in this or an
  /// earlier, failed Configure(): its multi-turn position restarted within one turn.
  std::array<bool, 2> rebooted{false, false};
  std::array<std::uint8_t, 2> hardware_error{0, 0};  ///< the error bits that caused the reboot
  std::string description;  ///< for the log: where, at which speed, firmware, mode
};

class ServoPair {
 public:
  virtual ~ServoPair() = default;

  /// Bus IDs, [coiling, releasing]; valid in every state.
  virtual std::array<std::uint8_t, 2> ids() const = 0;
  /// The servos' bus watchdog, ms (0: none): how long the host may be silent before they stop.
  virtual double watchdog_ms() const = 0;

  /// UNCONFIGURED -> INACTIVE: opens the bus (re-opens it when called again), finds both servos,
  /// reboots one that is in shutdown, turns torque off, programs velocity mode, limits and the
  /// bus watchdog, goal 0. Throws (ServoError or std::exception: a missing device) and stays
  /// UNCONFIGURED on failure. May block for a few hundred ms (reboots).
  virtual ServoConfigureReport Configure() = 0;
  /// INACTIVE -> ACTIVE: goal 0, torque on. Idempotent, so a lost reply may be retried.
  virtual void Activate() = 0;
  /// -> INACTIVE: goal 0 and torque off on both, every error ignored (the safe stop). Any state;
  /// does nothing while UNCONFIGURED.
  virtual void Deactivate() noexcept = 0;
  /// -> UNCONFIGURED: closes the bus without touching the servos (Deactivate() first).
  virtual void Release() noexcept = 0;

  /// INACTIVE or ACTIVE: both goal velocities, rad/s at the shaft, clamped to the programmed limit;
  /// sign as the servo counts it. Goal only, no reply awaited: the bus is free again as soon as the
  /// bytes are out. Hot path: allocates nothing unless it throws.
  virtual void Write(const std::array<double, 2>& goal_rad_s) = 0;
  /// INACTIVE or ACTIVE: both servos' fast state. Returns false when a servo reports a hardware
  /// alert (readings still filled; AlertDetail() says which). Hot path as Write().
  virtual bool Read(std::array<ServoReading, 2>& readings) = 0;
  /// After Read() returned false: which servo alerted and how, for the log and the FAULT.
  virtual std::string AlertDetail() const = 0;
  /// INACTIVE or ACTIVE: one servo's slow state (index 0 or 1).
  virtual ServoHealth ReadHealth(std::size_t index) = 0;
  /// INACTIVE or ACTIVE: clears a bus-watchdog trip on both servos and arms it again.
  virtual void RearmWatchdog() = 0;
};

}  // namespace tentacle::actuation
