// Control table lookups.
#include "tentacle/dynamixel/control_table.h"

namespace tentacle::dynamixel::xm430 {

const Entry* const kEntries[] = {
    &kModelNumberEntry,
    &kFirmwareVersion,
    &kId,
    &kBaudRate,
    &kReturnDelayTime,
    &kDriveMode,
    &kOperatingMode,
    &kProtocolType,
    &kHomingOffset,
    &kMovingThreshold,
    &kTemperatureLimit,
    &kMaxVoltageLimit,
    &kMinVoltageLimit,
    &kPwmLimit,
    &kCurrentLimit,
    &kVelocityLimit,
    &kMaxPositionLimit,
    &kMinPositionLimit,
    &kShutdown,
    &kTorqueEnable,
    &kLed,
    &kStatusReturnLevel,
    &kRegisteredInstruction,
    &kHardwareErrorStatus,
    &kVelocityIGain,
    &kVelocityPGain,
    &kBusWatchdog,
    &kGoalPwm,
    &kGoalCurrent,
    &kGoalVelocity,
    &kProfileAcceleration,
    &kProfileVelocity,
    &kGoalPosition,
    &kRealtimeTick,
    &kMoving,
    &kMovingStatus,
    &kPresentPwm,
    &kPresentCurrent,
    &kPresentVelocity,
    &kPresentPosition,
    &kVelocityTrajectory,
    &kPositionTrajectory,
    &kPresentInputVoltage,
    &kPresentTemperature,
};
const int kEntryCount = static_cast<int>(sizeof(kEntries) / sizeof(kEntries[0]));

const Entry* FindEntry(std::uint16_t address) {
  for (int i = 0; i < kEntryCount; ++i) {
    if (kEntries[i]->address == address) return kEntries[i];
  }
  return nullptr;
}

int BaudOfCode(std::uint8_t code) {
  static const int kBauds[] = {9600, 57600, 115200, 1000000, 2000000, 3000000, 4000000, 4500000};
  return code < 8 ? kBauds[code] : 0;
}

int CodeOfBaud(int baud) {
  for (std::uint8_t code = 0; code < 8; ++code) {
    if (BaudOfCode(code) == baud) return code;
  }
  return -1;
}

const char* HardwareErrorName(std::uint8_t bit) {
  switch (bit) {
    case kInputVoltageError:
      return "Input Voltage Error";
    case kOverheatingError:
      return "Overheating Error";
    case kMotorEncoderError:
      return "Motor Encoder Error";
    case kElectricalShockError:
      return "Electrical Shock Error";
    case kOverloadError:
      return "Overload Error";
    default:
      return "unknown hardware error";
  }
}

}  // namespace tentacle::dynamixel::xm430
