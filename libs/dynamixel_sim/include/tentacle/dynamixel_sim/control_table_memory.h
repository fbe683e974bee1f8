// The control table of one simulated XM430-W210 as the servo holds it: a byte array of the whole
// address space with the entries of libs/dynamixel's table (plus the few it leaves out), their
// factory defaults, and the rules a host write must pass (access, EEPROM lock, whole entries,
// ranges, limits, the bus-watchdog lock on the goals), each failing with the status error the
// servo returns. Fixed size, no allocation.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "tentacle/dynamixel/control_table.h"
#include "tentacle/dynamixel/protocol.h"

namespace tentacle::dynamixel_sim {

/// Address space up to Indirect Data 56 (661).
constexpr std::size_t kTableSize = 662;

// Entries of the XM430-W210 control table that libs/dynamixel does not list; same rules.
namespace extra {
using dynamixel::xm430::Access;
using dynamixel::xm430::Entry;
inline constexpr Entry kModelInformation{"Model Information", 2,    4, Access::kRead, true, 0,
                                         INT32_MAX,           false};
inline constexpr Entry kSecondaryId{"Secondary ID", 12, 1, Access::kReadWrite, true, 0, 255, false};
inline constexpr Entry kStartupConfiguration{
    "Startup Configuration", 60, 1, Access::kReadWrite, true, 0, 3, false};
inline constexpr Entry kPositionDGain{
    "Position D Gain", 80, 2, Access::kReadWrite, false, 0, 16383, false};
inline constexpr Entry kPositionIGain{
    "Position I Gain", 82, 2, Access::kReadWrite, false, 0, 16383, false};
inline constexpr Entry kPositionPGain{
    "Position P Gain", 84, 2, Access::kReadWrite, false, 0, 16383, false};
inline constexpr Entry kFeedforward2ndGain{
    "Feedforward 2nd Gain", 88, 2, Access::kReadWrite, false, 0, 16383, false};
inline constexpr Entry kFeedforward1stGain{
    "Feedforward 1st Gain", 90, 2, Access::kReadWrite, false, 0, 16383, false};
inline constexpr Entry kBackupReady{"Backup Ready", 147, 1, Access::kRead, false, 0, 1, false};
}  // namespace extra

/// Conditions of the servo a write is checked against.
struct WriteContext {
  bool torque_enabled = false;  ///< EEPROM locked
  bool watchdog_error = false;  ///< Bus Watchdog reads -1: goals are read-only
};

class ControlTableMemory {
 public:
  ControlTableMemory();

  /// Factory defaults (EEPROM and RAM) with the given ID, firmware version and Baud Rate(8) code.
  void LoadDefaults(std::uint8_t id, std::uint8_t firmware, std::uint8_t baud_code);
  /// RAM area (64 and up) back to its power-on values; EEPROM kept (a reboot).
  void LoadRamDefaults();

  /// Decoded value of an entry (sign-extended when the entry is signed).
  std::int32_t Get(const dynamixel::xm430::Entry& entry) const;
  /// Stores a value without any check (the firmware's own updates).
  void Set(const dynamixel::xm430::Entry& entry, std::int32_t value);

  /// A host read of [address, address + length): inside the address space (reserved bytes read
  /// as 0), length > 0.
  dynamixel::StatusError CheckRead(std::uint16_t address, std::size_t length) const;
  void Read(std::uint16_t address, std::size_t length, std::uint8_t* out) const;

  /// A host write, all or nothing: every byte in a writable entry, whole entries only, EEPROM
  /// unlocked, values in range, goals within their limits and not locked by the watchdog.
  /// Access Error: read-only, undefined or mid-entry start, EEPROM with torque on. Data Length
  /// Error: no data, or the data ends inside an entry. Data Range Error: outside the entry's
  /// range, or a goal while the watchdog has tripped. Data Limit Error: Goal Velocity beyond
  /// Velocity Limit(44), Goal Current beyond Current Limit(38), Goal PWM beyond PWM Limit(36).
  dynamixel::StatusError CheckWrite(std::uint16_t address, const std::uint8_t* data,
                                    std::size_t size, const WriteContext& context) const;
  /// Copies the bytes in (after CheckWrite).
  void Apply(std::uint16_t address, const std::uint8_t* data, std::size_t size);

  /// The entry covering `address`, or nullptr (reserved byte).
  const dynamixel::xm430::Entry* EntryAt(std::uint16_t address) const;

  const std::uint8_t* bytes() const { return bytes_.data(); }

 private:
  std::array<std::uint8_t, kTableSize> bytes_{};
  std::array<const dynamixel::xm430::Entry*, kTableSize> entry_at_{};
};

/// Entries the simulated servo knows (libs/dynamixel's plus the extras), address order not
/// guaranteed.
extern const dynamixel::xm430::Entry* const kAllEntries[];
extern const std::size_t kAllEntryCount;

}  // namespace tentacle::dynamixel_sim
