// One simulated XM430-W210-R: its control table and the firmware around it. The instruction
// handlers (read, write, reg write/action, reboot, factory reset, clear) return the status error
// the servo would send; Tick() runs the firmware once per plant step: velocity profile, bus
// watchdog, hardware errors and shutdown (overload when the stall current persists, overheating,
// input voltage), and the Present values from the plant's motor. The behaviour follows
// ../shared/notes/dynamixel-xm430.md; where the manual is silent the choice is documented in
// docs/simulator-dynamixel.md. No allocation.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "tentacle/dynamixel/protocol.h"
#include "tentacle/dynamixel_sim/control_table_memory.h"
#include "tentacle/plant/plant.h"

namespace tentacle::dynamixel_sim {

struct ServoConfig {
  std::uint8_t id = 1;
  std::uint8_t firmware = 46;
  std::uint8_t baud_code = 3;  ///< Baud Rate(8): 3 = 1 Mbit/s
  /// Absolute encoder reading (0..4095) with the tentacle at rest: the horn was assembled so
  /// that rest reads 0 (Present Position is then the rotation since rest until a reboot).
  std::int32_t rest_encoder_pulses = 0;
  /// Overload Error once |current| stays above this fraction of the stall current (or of
  /// Current Limit, if lower) for overload_time_s (the time decays at half rate below it).
  double overload_current_fraction = 0.95;
  double overload_time_s = 2.0;
};

class Servo {
 public:
  explicit Servo(const ServoConfig& config);

  std::uint8_t id() const { return static_cast<std::uint8_t>(memory_.Get(dynamixel::xm430::kId)); }
  std::uint8_t firmware() const;
  std::uint8_t status_return_level() const;
  /// Return Delay Time(9) in ns (2 us units).
  std::int64_t return_delay_ns() const;
  /// Baud rate of Baud Rate(8), bit/s.
  int baud() const;
  bool torque_enabled() const;
  std::uint8_t hardware_error() const;
  bool watchdog_error() const;
  /// ERR byte's alert bit: set while Hardware Error Status is not 0.
  std::uint8_t alert() const { return hardware_error() != 0 ? dynamixel::kAlertBit : 0; }

  /// An instruction addressed to this servo (or broadcast) arrived: feeds the bus watchdog.
  void NoteInstruction(std::int64_t now_ns);

  dynamixel::StatusError Read(std::uint16_t address, std::size_t length, std::uint8_t* out) const;
  /// A host write; on success applies it with its side effects (Operating Mode resets, torque,
  /// watchdog clear). Torque on while a hardware error is latched is refused (Result Fail).
  dynamixel::StatusError Write(std::uint16_t address, const std::uint8_t* data, std::size_t size);
  /// Reg Write: checked like a write, kept until Action.
  dynamixel::StatusError RegWrite(std::uint16_t address, const std::uint8_t* data,
                                  std::size_t size);
  /// Action: Instruction Error without a registered write.
  dynamixel::StatusError Action();
  /// Reboot: RAM back to power-on values (torque off, hardware errors cleared, watchdog 0) and
  /// Present Position back within one turn; EEPROM kept.
  void Reboot();
  /// Factory Reset (0xFF all, 0x01 all but ID, 0x02 all but ID and baud): Access Error while
  /// torque is on (EEPROM locked), Data Range Error for another option.
  dynamixel::StatusError CheckFactoryReset(std::uint8_t option) const;
  void FactoryReset(std::uint8_t option);
  /// Clear (multi-turn): Present Position back within one turn; Result Fail while moving.
  dynamixel::StatusError ClearMultiTurn();

  /// What the firmware asks of the motor for the next plant step.
  plant::MotorInput MotorCommand() const;
  /// One firmware cycle after the plant stepped by dt_s: Present values, errors, watchdog,
  /// velocity profile. `now_ns` is the bus clock the watchdog compares with.
  void Tick(const plant::MotorOutput& motor, double supply_voltage_v, double dt_s,
            std::int64_t now_ns);

  /// Events of the last Tick() (for the service's log and tests).
  bool watchdog_tripped() const { return watchdog_tripped_; }
  bool shut_down() const { return shut_down_; }

  const ControlTableMemory& memory() const { return memory_; }
  const ServoConfig& config() const { return config_; }

 private:
  void AfterWrite(std::uint16_t address, std::size_t size, bool torque_was_on);
  void ResetPositionWithinTurn();
  WriteContext Context() const;

  ServoConfig config_;
  ControlTableMemory memory_;
  std::int64_t last_instruction_ns_ = 0;
  double trajectory_rad_s_ = 0.0;
  double overload_s_ = 0.0;
  std::int64_t position_pulses_ = 0;  ///< plant shaft rotation in pulses
  std::int64_t origin_pulses_ = 0;    ///< Present Position = pulses - origin + Homing Offset
  bool watchdog_tripped_ = false;
  bool shut_down_ = false;
  bool registered_ = false;
  std::uint16_t registered_address_ = 0;
  std::size_t registered_size_ = 0;
  std::array<std::uint8_t, dynamixel::kMaxParams> registered_data_{};
};

}  // namespace tentacle::dynamixel_sim
