// Control-table memory of a simulated XM430-W210.
#include "tentacle/dynamixel_sim/control_table_memory.h"

#include <cstring>

namespace tentacle::dynamixel_sim {

namespace xm = dynamixel::xm430;
using dynamixel::StatusError;

const xm::Entry* const kAllEntries[] = {
    &xm::kModelNumberEntry,
    &extra::kModelInformation,
    &xm::kFirmwareVersion,
    &xm::kId,
    &xm::kBaudRate,
    &xm::kReturnDelayTime,
    &xm::kDriveMode,
    &xm::kOperatingMode,
    &extra::kSecondaryId,
    &xm::kProtocolType,
    &xm::kHomingOffset,
    &xm::kMovingThreshold,
    &xm::kTemperatureLimit,
    &xm::kMaxVoltageLimit,
    &xm::kMinVoltageLimit,
    &xm::kPwmLimit,
    &xm::kCurrentLimit,
    &xm::kVelocityLimit,
    &xm::kMaxPositionLimit,
    &xm::kMinPositionLimit,
    &extra::kStartupConfiguration,
    &xm::kShutdown,
    &xm::kTorqueEnable,
    &xm::kLed,
    &xm::kStatusReturnLevel,
    &xm::kRegisteredInstruction,
    &xm::kHardwareErrorStatus,
    &xm::kVelocityIGain,
    &xm::kVelocityPGain,
    &extra::kPositionDGain,
    &extra::kPositionIGain,
    &extra::kPositionPGain,
    &extra::kFeedforward2ndGain,
    &extra::kFeedforward1stGain,
    &xm::kBusWatchdog,
    &xm::kGoalPwm,
    &xm::kGoalCurrent,
    &xm::kGoalVelocity,
    &xm::kProfileAcceleration,
    &xm::kProfileVelocity,
    &xm::kGoalPosition,
    &xm::kRealtimeTick,
    &xm::kMoving,
    &xm::kMovingStatus,
    &xm::kPresentPwm,
    &xm::kPresentCurrent,
    &xm::kPresentVelocity,
    &xm::kPresentPosition,
    &xm::kVelocityTrajectory,
    &xm::kPositionTrajectory,
    &xm::kPresentInputVoltage,
    &xm::kPresentTemperature,
    &extra::kBackupReady,
};
const std::size_t kAllEntryCount = sizeof(kAllEntries) / sizeof(kAllEntries[0]);

namespace {

std::int32_t Decode(const std::uint8_t* p, const xm::Entry& entry) {
  std::uint32_t raw = 0;
  for (int i = 0; i < entry.size; ++i) raw |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  if (entry.is_signed && entry.size < 4) {
    const std::uint32_t sign = 1u << (8 * entry.size - 1);
    if ((raw & sign) != 0) raw |= ~((sign << 1) - 1);
  }
  return static_cast<std::int32_t>(raw);
}

bool IsGoal(const xm::Entry& entry) {
  return entry.address == xm::kGoalPwm.address || entry.address == xm::kGoalCurrent.address ||
         entry.address == xm::kGoalVelocity.address || entry.address == xm::kGoalPosition.address;
}

std::int32_t Abs(std::int32_t v) { return v < 0 ? -v : v; }

}  // namespace

ControlTableMemory::ControlTableMemory() {
  entry_at_.fill(nullptr);
  for (std::size_t i = 0; i < kAllEntryCount; ++i) {
    const xm::Entry* entry = kAllEntries[i];
    for (int b = 0; b < entry->size; ++b) entry_at_[entry->address + b] = entry;
  }
}

const xm::Entry* ControlTableMemory::EntryAt(std::uint16_t address) const {
  return address < kTableSize ? entry_at_[address] : nullptr;
}

std::int32_t ControlTableMemory::Get(const xm::Entry& entry) const {
  return Decode(bytes_.data() + entry.address, entry);
}

void ControlTableMemory::Set(const xm::Entry& entry, std::int32_t value) {
  const auto raw = static_cast<std::uint32_t>(value);
  for (int i = 0; i < entry.size; ++i) {
    bytes_[entry.address + i] = static_cast<std::uint8_t>((raw >> (8 * i)) & 0xFF);
  }
}

void ControlTableMemory::LoadDefaults(std::uint8_t id, std::uint8_t firmware,
                                      std::uint8_t baud_code) {
  bytes_.fill(0);
  Set(xm::kModelNumberEntry, xm::kModelNumber);
  Set(extra::kModelInformation, 0);
  Set(xm::kFirmwareVersion, firmware);
  Set(xm::kId, id);
  Set(xm::kBaudRate, baud_code);
  Set(xm::kReturnDelayTime, 250);
  Set(xm::kDriveMode, 0);
  Set(xm::kOperatingMode, xm::kPositionMode);
  Set(extra::kSecondaryId, 255);
  Set(xm::kProtocolType, 2);
  Set(xm::kHomingOffset, 0);
  Set(xm::kMovingThreshold, 10);
  Set(xm::kTemperatureLimit, 80);
  Set(xm::kMaxVoltageLimit, 160);
  Set(xm::kMinVoltageLimit, 95);
  Set(xm::kPwmLimit, 885);
  Set(xm::kCurrentLimit, 1193);
  Set(xm::kVelocityLimit, 330);
  Set(xm::kMaxPositionLimit, 4095);
  Set(xm::kMinPositionLimit, 0);
  Set(extra::kStartupConfiguration, 0);
  Set(xm::kShutdown, 0x34);
  LoadRamDefaults();
}

void ControlTableMemory::LoadRamDefaults() {
  std::memset(bytes_.data() + xm::kTorqueEnable.address, 0, kTableSize - xm::kTorqueEnable.address);
  Set(xm::kStatusReturnLevel, 2);
  Set(xm::kVelocityIGain, 1920);
  Set(xm::kVelocityPGain, 100);
  Set(extra::kPositionPGain, 800);
  Set(xm::kGoalPwm, Get(xm::kPwmLimit));
  Set(xm::kGoalCurrent, Get(xm::kCurrentLimit));
}

StatusError ControlTableMemory::CheckRead(std::uint16_t address, std::size_t length) const {
  if (length == 0) return StatusError::kDataLengthError;
  if (address + length > kTableSize) return StatusError::kAccessError;
  return StatusError::kNone;
}

void ControlTableMemory::Read(std::uint16_t address, std::size_t length, std::uint8_t* out) const {
  std::memcpy(out, bytes_.data() + address, length);
}

StatusError ControlTableMemory::CheckWrite(std::uint16_t address, const std::uint8_t* data,
                                           std::size_t size, const WriteContext& context) const {
  if (size == 0) return StatusError::kDataLengthError;
  if (address + size > kTableSize) return StatusError::kAccessError;
  const std::size_t end = address + size;
  // Structure first: every byte in a writable entry, whole entries.
  for (std::size_t pos = address; pos < end;) {
    const xm::Entry* entry = entry_at_[pos];
    if (entry == nullptr || entry->address != pos) return StatusError::kAccessError;
    if (entry->access != xm::Access::kReadWrite) return StatusError::kAccessError;
    if (entry->eeprom && context.torque_enabled) return StatusError::kAccessError;
    if (pos + entry->size > end) return StatusError::kDataLengthError;
    pos += entry->size;
  }
  // Then the values.
  for (std::size_t pos = address; pos < end;) {
    const xm::Entry& entry = *entry_at_[pos];
    const std::int32_t value = Decode(data + (pos - address), entry);
    const bool is_watchdog = entry.address == xm::kBusWatchdog.address;
    if (!is_watchdog && (value < entry.min || value > entry.max)) {
      return StatusError::kDataRangeError;
    }
    if (is_watchdog) {
      // 0 clears a trip, 1..127 arms it; while tripped only 0 is taken.
      if (value < 0 || value > 127 || (context.watchdog_error && value != 0)) {
        return StatusError::kDataRangeError;
      }
    }
    if (entry.address == xm::kOperatingMode.address && value != xm::kCurrentMode &&
        value != xm::kVelocityMode && value != xm::kPositionMode &&
        value != xm::kExtendedPositionMode && value != xm::kCurrentBasedPositionMode &&
        value != xm::kPwmMode) {
      return StatusError::kDataRangeError;
    }
    if (context.watchdog_error && IsGoal(entry)) return StatusError::kDataRangeError;
    if (entry.address == xm::kGoalVelocity.address && Abs(value) > Get(xm::kVelocityLimit)) {
      return StatusError::kDataLimitError;
    }
    if (entry.address == xm::kGoalCurrent.address && Abs(value) > Get(xm::kCurrentLimit)) {
      return StatusError::kDataLimitError;
    }
    if (entry.address == xm::kGoalPwm.address && Abs(value) > Get(xm::kPwmLimit)) {
      return StatusError::kDataLimitError;
    }
    pos += entry.size;
  }
  return StatusError::kNone;
}

void ControlTableMemory::Apply(std::uint16_t address, const std::uint8_t* data, std::size_t size) {
  std::memcpy(bytes_.data() + address, data, size);
}

}  // namespace tentacle::dynamixel_sim
