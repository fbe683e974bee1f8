// The XM430-W210-R control table as typed entries, with the unit conversions of the e-manual
// (0.229 rpm, 2.69 mA, 360/4096 degrees, 0.1 V). Addresses, sizes, access and ranges follow
// ../shared/notes/dynamixel-xm430.md.
#pragma once

#include <cstdint>

namespace tentacle::dynamixel::xm430 {

constexpr std::uint16_t kModelNumber = 1030;

enum class Access : std::uint8_t { kRead, kReadWrite };

struct Entry {
  const char* name;
  std::uint16_t address;
  std::uint8_t size;  ///< bytes, little-endian
  Access access;
  bool eeprom;       ///< writable only with torque off
  std::int32_t min;  ///< valid range of a write (raw units)
  std::int32_t max;
  bool is_signed;
};

// EEPROM area.
inline constexpr Entry kModelNumberEntry{"Model Number", 0, 2,     Access::kRead,
                                         true,           0, 65535, false};
inline constexpr Entry kFirmwareVersion{
    "Firmware Version", 6, 1, Access::kRead, true, 0, 255, false};
inline constexpr Entry kId{"ID", 7, 1, Access::kReadWrite, true, 0, 252, false};
inline constexpr Entry kBaudRate{"Baud Rate", 8, 1, Access::kReadWrite, true, 0, 7, false};
inline constexpr Entry kReturnDelayTime{
    "Return Delay Time", 9, 1, Access::kReadWrite, true, 0, 254, false};
inline constexpr Entry kDriveMode{"Drive Mode", 10, 1, Access::kReadWrite, true, 0, 5, false};
inline constexpr Entry kOperatingMode{
    "Operating Mode", 11, 1, Access::kReadWrite, true, 0, 16, false};
inline constexpr Entry kProtocolType{"Protocol Type", 13, 1, Access::kReadWrite, true, 1, 2, false};
inline constexpr Entry kHomingOffset{"Homing Offset", 20,      4,   Access::kReadWrite, true,
                                     -1044479,        1044479, true};
inline constexpr Entry kMovingThreshold{
    "Moving Threshold", 24, 4, Access::kReadWrite, true, 0, 1023, false};
inline constexpr Entry kTemperatureLimit{
    "Temperature Limit", 31, 1, Access::kReadWrite, true, 0, 100, false};
inline constexpr Entry kMaxVoltageLimit{
    "Max Voltage Limit", 32, 2, Access::kReadWrite, true, 95, 160, false};
inline constexpr Entry kMinVoltageLimit{
    "Min Voltage Limit", 34, 2, Access::kReadWrite, true, 95, 160, false};
inline constexpr Entry kPwmLimit{"PWM Limit", 36, 2, Access::kReadWrite, true, 0, 885, false};
inline constexpr Entry kCurrentLimit{
    "Current Limit", 38, 2, Access::kReadWrite, true, 0, 1193, false};
inline constexpr Entry kVelocityLimit{
    "Velocity Limit", 44, 4, Access::kReadWrite, true, 0, 1023, false};
inline constexpr Entry kMaxPositionLimit{
    "Max Position Limit", 48, 4, Access::kReadWrite, true, 0, 4095, false};
inline constexpr Entry kMinPositionLimit{
    "Min Position Limit", 52, 4, Access::kReadWrite, true, 0, 4095, false};
inline constexpr Entry kShutdown{"Shutdown", 63, 1, Access::kReadWrite, true, 0, 255, false};
// RAM area.
inline constexpr Entry kTorqueEnable{"Torque Enable", 64, 1, Access::kReadWrite,
                                     false,           0,  1, false};
inline constexpr Entry kLed{"LED", 65, 1, Access::kReadWrite, false, 0, 1, false};
inline constexpr Entry kStatusReturnLevel{
    "Status Return Level", 68, 1, Access::kReadWrite, false, 0, 2, false};
inline constexpr Entry kRegisteredInstruction{
    "Registered Instruction", 69, 1, Access::kRead, false, 0, 1, false};
inline constexpr Entry kHardwareErrorStatus{
    "Hardware Error Status", 70, 1, Access::kRead, false, 0, 255, false};
inline constexpr Entry kVelocityIGain{
    "Velocity I Gain", 76, 2, Access::kReadWrite, false, 0, 16383, false};
inline constexpr Entry kVelocityPGain{
    "Velocity P Gain", 78, 2, Access::kReadWrite, false, 0, 16383, false};
inline constexpr Entry kBusWatchdog{"Bus Watchdog", 98, 1,   Access::kReadWrite,
                                    false,          0,  127, false};
inline constexpr Entry kGoalPwm{"Goal PWM", 100, 2, Access::kReadWrite, false, -885, 885, true};
inline constexpr Entry kGoalCurrent{"Goal Current", 102,   2,    Access::kReadWrite,
                                    false,          -1193, 1193, true};
/// Range is +/- Velocity Limit (checked against the servo's current limit, not these bounds).
inline constexpr Entry kGoalVelocity{"Goal Velocity", 104,   4,    Access::kReadWrite,
                                     false,           -1023, 1023, true};
inline constexpr Entry kProfileAcceleration{
    "Profile Acceleration", 108, 4, Access::kReadWrite, false, 0, 32767, false};
inline constexpr Entry kProfileVelocity{
    "Profile Velocity", 112, 4, Access::kReadWrite, false, 0, 32767, false};
inline constexpr Entry kGoalPosition{"Goal Position", 116, 4,    Access::kReadWrite,
                                     false,           0,   4095, true};
inline constexpr Entry kRealtimeTick{"Realtime Tick", 120, 2,     Access::kRead,
                                     false,           0,   32767, false};
inline constexpr Entry kMoving{"Moving", 122, 1, Access::kRead, false, 0, 1, false};
inline constexpr Entry kMovingStatus{"Moving Status", 123, 1, Access::kRead, false, 0, 255, false};
inline constexpr Entry kPresentPwm{"Present PWM", 124, 2, Access::kRead, false, -885, 885, true};
inline constexpr Entry kPresentCurrent{
    "Present Current", 126, 2, Access::kRead, false, -32768, 32767, true};
inline constexpr Entry kPresentVelocity{"Present Velocity", 128,       4,   Access::kRead, false,
                                        INT32_MIN,          INT32_MAX, true};
inline constexpr Entry kPresentPosition{"Present Position", 132,       4,   Access::kRead, false,
                                        INT32_MIN,          INT32_MAX, true};
inline constexpr Entry kVelocityTrajectory{
    "Velocity Trajectory", 136, 4, Access::kRead, false, INT32_MIN, INT32_MAX, true};
inline constexpr Entry kPositionTrajectory{
    "Position Trajectory", 140, 4, Access::kRead, false, INT32_MIN, INT32_MAX, true};
inline constexpr Entry kPresentInputVoltage{
    "Present Input Voltage", 144, 2, Access::kRead, false, 0, 65535, false};
inline constexpr Entry kPresentTemperature{
    "Present Temperature", 146, 1, Access::kRead, false, 0, 255, false};

/// Every entry, in address order (for the simulator's access checks and for tools).
extern const Entry* const kEntries[];
extern const int kEntryCount;
/// The entry that starts at `address`, or nullptr.
const Entry* FindEntry(std::uint16_t address);

/// Present Current + Present Velocity + Present Position: one sync read of 10 bytes.
constexpr std::uint16_t kStateBlockAddress = 126;
constexpr std::uint16_t kStateBlockSize = 10;

enum OperatingMode : std::uint8_t {
  kCurrentMode = 0,
  kVelocityMode = 1,
  kPositionMode = 3,
  kExtendedPositionMode = 4,
  kCurrentBasedPositionMode = 5,
  kPwmMode = 16,
};

// Hardware Error Status bits.
constexpr std::uint8_t kInputVoltageError = 0x01;
constexpr std::uint8_t kOverheatingError = 0x04;
constexpr std::uint8_t kMotorEncoderError = 0x08;
constexpr std::uint8_t kElectricalShockError = 0x10;
constexpr std::uint8_t kOverloadError = 0x20;

// Units.
constexpr double kPi = 3.14159265358979323846;
constexpr double kRpmPerVelocityUnit = 0.229;
constexpr double kRadSPerVelocityUnit = kRpmPerVelocityUnit * 2.0 * kPi / 60.0;
constexpr double kMaPerCurrentUnit = 2.69;
constexpr double kRadPerPositionUnit = 2.0 * kPi / 4096.0;
constexpr double kDegPerPositionUnit = 360.0 / 4096.0;
constexpr double kVoltPerVoltageUnit = 0.1;
constexpr double kUsPerReturnDelayUnit = 2.0;
constexpr double kMsPerWatchdogUnit = 20.0;

inline double VelocityRadS(std::int32_t raw) { return raw * kRadSPerVelocityUnit; }
inline std::int32_t VelocityRaw(double rad_s) {
  const double raw = rad_s / kRadSPerVelocityUnit;
  return static_cast<std::int32_t>(raw < 0 ? raw - 0.5 : raw + 0.5);
}
inline double CurrentMa(std::int16_t raw) { return raw * kMaPerCurrentUnit; }
inline double PositionRad(std::int32_t raw) { return raw * kRadPerPositionUnit; }
inline double PositionDeg(std::int32_t raw) { return raw * kDegPerPositionUnit; }
inline double VoltageV(std::uint16_t raw) { return raw * kVoltPerVoltageUnit; }

/// Baud rate of a Baud Rate(8) value (0..7), 0 if unknown.
int BaudOfCode(std::uint8_t code);
/// Baud Rate(8) value of a baud rate, -1 if the servo has none.
int CodeOfBaud(int baud);

/// Name of one Hardware Error Status bit (e.g. kOverloadError -> "Overload Error").
const char* HardwareErrorName(std::uint8_t bit);

}  // namespace tentacle::dynamixel::xm430
