// The simulated servos on packets, without a pty: every status error, who answers what, the
// Return Delay Time, Status Return Level, the bus watchdog, the EEPROM lock, the velocity
// profile, shutdown on overload and the reboot that clears it, Fast Sync Read against the
// fact sheet's worked reply.
#include <gtest/gtest.h>

#include <vector>

#include "tentacle/dynamixel/control_table.h"
#include "tentacle/dynamixel/protocol.h"
#include "tentacle/dynamixel_sim/endpoint.h"

namespace tentacle::dynamixel_sim {
namespace {

namespace xm = dynamixel::xm430;
using dynamixel::Decoder;
using dynamixel::Packet;
using dynamixel::PacketBuffer;
using dynamixel::StatusError;

std::vector<std::uint8_t> Hex(std::initializer_list<int> bytes) {
  std::vector<std::uint8_t> out;
  for (int b : bytes) out.push_back(static_cast<std::uint8_t>(b));
  return out;
}

Packet Decode(const PacketBuffer& buffer) {
  Decoder decoder;
  decoder.Feed(buffer.data(), buffer.size);
  Packet packet;
  EXPECT_TRUE(decoder.Next(packet));
  return packet;
}

class Bus : public ::testing::Test {
 protected:
  Bus() : servos_{Servo({1}), Servo({2})}, endpoint_(ptrs_.data(), 2) {}

  /// Sends an encoded instruction and returns the decoded replies.
  std::vector<Packet> Send(const PacketBuffer& instruction) {
    const Packet packet = Decode(instruction);
    const std::size_t n = endpoint_.Handle(packet, now_ns_);
    std::vector<Packet> replies;
    for (std::size_t i = 0; i < n; ++i) replies.push_back(Decode(endpoint_.reply(i).packet));
    return replies;
  }
  std::uint8_t WriteError(std::uint8_t id, std::uint16_t address, std::vector<std::uint8_t> data) {
    PacketBuffer out;
    dynamixel::EncodeWrite(id, address, data.data(), data.size(), out);
    auto replies = Send(out);
    EXPECT_EQ(replies.size(), 1u);
    return replies.empty() ? 0xFF : replies[0].error;
  }
  std::uint8_t Write1(std::uint8_t id, std::uint16_t address, std::uint8_t v) {
    return WriteError(id, address, {v});
  }
  std::uint8_t Write4(std::uint8_t id, std::uint16_t address, std::int32_t v) {
    std::vector<std::uint8_t> data(4);
    dynamixel::PutU32(data.data(), static_cast<std::uint32_t>(v));
    return WriteError(id, address, data);
  }
  std::int32_t ReadValue(std::uint8_t id, const xm::Entry& entry) {
    PacketBuffer out;
    dynamixel::EncodeRead(id, entry.address, entry.size, out);
    auto replies = Send(out);
    EXPECT_EQ(replies.size(), 1u);
    if (replies.empty()) return INT32_MIN;
    EXPECT_EQ(replies[0].error & 0x7F, 0);
    std::int32_t value = 0;
    for (int i = 0; i < entry.size; ++i) value |= replies[0].params[i] << (8 * i);
    if (entry.is_signed && entry.size == 2) value = static_cast<std::int16_t>(value);
    return value;
  }
  /// Runs the firmware for `seconds` at 1 kHz with a motor output.
  void Tick(Servo& servo, const plant::MotorOutput& motor, double seconds) {
    const int steps = static_cast<int>(seconds * 1000.0 + 0.5);
    for (int i = 0; i < steps; ++i) {
      now_ns_ += 1'000'000;
      servo.Tick(motor, 12.0, 1e-3, now_ns_);
    }
  }
  void VelocityModeTorqueOn(std::uint8_t id) {
    ASSERT_EQ(Write1(id, xm::kOperatingMode.address, xm::kVelocityMode), 0);
    ASSERT_EQ(Write1(id, xm::kTorqueEnable.address, 1), 0);
  }

  std::array<Servo, 2> servos_;
  std::array<Servo*, 2> ptrs_{&servos_[0], &servos_[1]};
  Endpoint endpoint_;
  std::int64_t now_ns_ = 1'000'000'000;
};

TEST_F(Bus, PingAnswersModelAndFirmwareAsTheWorkedPacket) {
  std::array<Servo, 1> servo{Servo({1, 38})};
  Servo* ptr = &servo[0];
  Endpoint endpoint(&ptr, 1);
  PacketBuffer ping;
  dynamixel::EncodePing(1, ping);
  ASSERT_EQ(endpoint.Handle(Decode(ping), 0), 1u);
  const auto expected =
      Hex({0xFF, 0xFF, 0xFD, 0x00, 0x01, 0x07, 0x00, 0x55, 0x00, 0x06, 0x04, 0x26, 0x65, 0x5D});
  const PacketBuffer& reply = endpoint.reply(0).packet;
  EXPECT_EQ(std::vector<std::uint8_t>(reply.data(), reply.data() + reply.size), expected);
}

TEST_F(Bus, BroadcastPingAnswersEveryServoInIdOrder) {
  PacketBuffer ping;
  dynamixel::EncodePing(dynamixel::kBroadcastId, ping);
  auto replies = Send(ping);
  ASSERT_EQ(replies.size(), 2u);
  EXPECT_EQ(replies[0].id, 1);
  EXPECT_EQ(replies[1].id, 2);
  EXPECT_EQ(dynamixel::GetU16(replies[0].params.data()), xm::kModelNumber);
  EXPECT_EQ(replies[0].params[2], 46);
}

TEST_F(Bus, OtherIdsAndBroadcastReadWriteGetNoReply) {
  PacketBuffer out;
  dynamixel::EncodePing(3, out);
  EXPECT_TRUE(Send(out).empty());
  dynamixel::EncodeRead(dynamixel::kBroadcastId, xm::kPresentPosition.address, 4, out);
  EXPECT_TRUE(Send(out).empty());
  const std::uint8_t led = 1;
  dynamixel::EncodeWrite(dynamixel::kBroadcastId, xm::kLed.address, &led, 1, out);
  EXPECT_TRUE(Send(out).empty());
  // ...but the broadcast write was executed by both.
  EXPECT_EQ(ReadValue(1, xm::kLed), 1);
  EXPECT_EQ(ReadValue(2, xm::kLed), 1);
}

TEST_F(Bus, UnknownInstructionIsInstructionError) {
  PacketBuffer out;
  dynamixel::EncodePacket(1, static_cast<dynamixel::Instruction>(0x77), nullptr, 0, out);
  auto replies = Send(out);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].error, static_cast<std::uint8_t>(StatusError::kInstructionError));
}

TEST_F(Bus, BadCrcWithIntactIdIsCrcError) {
  PacketBuffer ping;
  dynamixel::EncodePing(2, ping);
  ping.bytes[ping.size - 1] ^= 0x5A;
  FrameReader reader;
  reader.Feed(ping.data(), ping.size);
  Frame frame;
  Packet packet;
  ASSERT_TRUE(reader.Next(frame, packet));
  EXPECT_EQ(frame.kind, Frame::Kind::kBadCrc);
  EXPECT_EQ(frame.id, 2);
  EXPECT_EQ(frame.wire_bytes, ping.size);
  ASSERT_EQ(endpoint_.HandleBadCrc(frame.id), 1u);
  const Packet reply = Decode(endpoint_.reply(0).packet);
  EXPECT_EQ(reply.id, 2);
  EXPECT_EQ(reply.error, static_cast<std::uint8_t>(StatusError::kCrcError));
  // A broadcast or foreign ID with a bad CRC: nobody answers.
  EXPECT_EQ(endpoint_.HandleBadCrc(dynamixel::kBroadcastId), 0u);
  EXPECT_EQ(endpoint_.HandleBadCrc(9), 0u);
}

TEST_F(Bus, FrameReaderSkipsGarbageAndKeepsSplitPackets) {
  PacketBuffer ping;
  dynamixel::EncodePing(1, ping);
  std::vector<std::uint8_t> stream = {0x00, 0x13, 0xFF};
  stream.insert(stream.end(), ping.data(), ping.data() + ping.size);
  FrameReader reader;
  Frame frame;
  Packet packet;
  reader.Feed(stream.data(), 6);
  EXPECT_FALSE(reader.Next(frame, packet));
  reader.Feed(stream.data() + 6, stream.size() - 6);
  ASSERT_TRUE(reader.Next(frame, packet));
  EXPECT_EQ(frame.kind, Frame::Kind::kPacket);
  EXPECT_EQ(packet.instruction, static_cast<std::uint8_t>(dynamixel::Instruction::kPing));
  EXPECT_EQ(reader.garbage_bytes(), 3u);
}

// The actuation's goal Sync Write of +3 / -3 rad/s as a host writes it (its payload ends in
// 83 FF FF FF), split at every byte: the reader hands out the one packet every time.
TEST_F(Bus, FrameReaderTakesAGoalSyncWriteSplitAnywhere) {
  const std::vector<std::uint8_t> sync = {0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x11, 0x00, 0x83,
                                          0x68, 0x00, 0x04, 0x00, 0x01, 0x7D, 0x00, 0x00,
                                          0x00, 0x02, 0x83, 0xFF, 0xFF, 0xFF, 0x3F, 0x7E};
  for (std::size_t split = 0; split <= sync.size(); ++split) {
    FrameReader reader;
    Frame frame;
    Packet packet;
    std::size_t taken = reader.Feed(sync.data(), split);
    int packets = 0;
    while (reader.Next(frame, packet)) ++packets;
    while (taken < sync.size()) {
      taken += reader.Feed(sync.data() + taken, sync.size() - taken);
      while (reader.Next(frame, packet)) ++packets;
    }
    ASSERT_EQ(packets, 1) << "split at " << split;
    EXPECT_EQ(frame.kind, Frame::Kind::kPacket) << "split at " << split;
    EXPECT_EQ(packet.instruction, static_cast<std::uint8_t>(dynamixel::Instruction::kSyncWrite));
    EXPECT_EQ(packet.param_count, 14u) << "split at " << split;
  }
}

TEST_F(Bus, GoalSyncWriteSetsBothServos) {
  VelocityModeTorqueOn(1);
  VelocityModeTorqueOn(2);
  const std::vector<std::uint8_t> sync = {0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x11, 0x00, 0x83,
                                          0x68, 0x00, 0x04, 0x00, 0x01, 0x7D, 0x00, 0x00,
                                          0x00, 0x02, 0x83, 0xFF, 0xFF, 0xFF, 0x3F, 0x7E};
  FrameReader reader;
  reader.Feed(sync.data(), sync.size());
  Frame frame;
  Packet packet;
  ASSERT_TRUE(reader.Next(frame, packet));
  EXPECT_EQ(endpoint_.Handle(packet, now_ns_), 0u);
  EXPECT_EQ(ReadValue(1, xm::kGoalVelocity), 125);
  EXPECT_EQ(ReadValue(2, xm::kGoalVelocity), -125);
}

TEST_F(Bus, EepromIsLockedWhileTorqueIsOn) {
  ASSERT_EQ(Write1(1, xm::kTorqueEnable.address, 1), 0);
  EXPECT_EQ(Write1(1, xm::kOperatingMode.address, xm::kVelocityMode),
            static_cast<std::uint8_t>(StatusError::kAccessError));
  EXPECT_EQ(Write1(1, xm::kReturnDelayTime.address, 0),
            static_cast<std::uint8_t>(StatusError::kAccessError));
  ASSERT_EQ(Write1(1, xm::kTorqueEnable.address, 0), 0);
  EXPECT_EQ(Write1(1, xm::kOperatingMode.address, xm::kVelocityMode), 0);
  EXPECT_EQ(ReadValue(1, xm::kOperatingMode), xm::kVelocityMode);
}

TEST_F(Bus, ReadOnlyUndefinedAndMidEntryWritesAreAccessErrors) {
  const auto access = static_cast<std::uint8_t>(StatusError::kAccessError);
  EXPECT_EQ(Write4(1, xm::kPresentPosition.address, 5), access);
  EXPECT_EQ(Write1(1, xm::kHardwareErrorStatus.address, 0), access);
  EXPECT_EQ(Write1(1, 14, 0), access);   // reserved byte
  EXPECT_EQ(Write1(1, 105, 0), access);  // inside Goal Velocity
  EXPECT_EQ(Write1(1, 700, 0), access);  // beyond the table
}

TEST_F(Bus, OutOfRangeGoalsAndValues) {
  VelocityModeTorqueOn(1);
  EXPECT_EQ(Write4(1, xm::kGoalVelocity.address, 331),
            static_cast<std::uint8_t>(StatusError::kDataLimitError));
  EXPECT_EQ(Write4(1, xm::kGoalVelocity.address, -331),
            static_cast<std::uint8_t>(StatusError::kDataLimitError));
  EXPECT_EQ(Write4(1, xm::kGoalVelocity.address, 5000),
            static_cast<std::uint8_t>(StatusError::kDataRangeError));
  EXPECT_EQ(Write4(1, xm::kGoalVelocity.address, 330), 0);
  EXPECT_EQ(Write1(1, xm::kTorqueEnable.address, 2),
            static_cast<std::uint8_t>(StatusError::kDataRangeError));
  EXPECT_EQ(Write4(1, xm::kProfileAcceleration.address, 40000),
            static_cast<std::uint8_t>(StatusError::kDataRangeError));
  // A failed write changes nothing.
  EXPECT_EQ(ReadValue(1, xm::kGoalVelocity), 330);
}

TEST_F(Bus, WrongParameterLengthIsDataLengthError) {
  const auto length = static_cast<std::uint8_t>(StatusError::kDataLengthError);
  EXPECT_EQ(WriteError(1, xm::kGoalVelocity.address, {0x10, 0x00}), length);
  const std::uint8_t three[3] = {0x84, 0x00, 0x04};
  PacketBuffer out;
  dynamixel::EncodePacket(1, dynamixel::Instruction::kRead, three, 3, out);
  auto replies = Send(out);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].error, length);
  dynamixel::EncodePacket(1, dynamixel::Instruction::kWrite, three, 2, out);  // address only
  replies = Send(out);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].error, length);
}

TEST_F(Bus, ReturnDelayTimeAndStatusReturnLevel) {
  PacketBuffer ping;
  dynamixel::EncodePing(1, ping);
  ASSERT_EQ(endpoint_.Handle(Decode(ping), now_ns_), 1u);
  EXPECT_EQ(endpoint_.reply(0).return_delay_ns, 500'000);  // 250 x 2 us
  ASSERT_EQ(Write1(1, xm::kReturnDelayTime.address, 0), 0);
  ASSERT_EQ(endpoint_.Handle(Decode(ping), now_ns_), 1u);
  EXPECT_EQ(endpoint_.reply(0).return_delay_ns, 0);

  ASSERT_EQ(Write1(1, xm::kStatusReturnLevel.address, 1), 0);
  const std::uint8_t led = 1;
  PacketBuffer out;
  dynamixel::EncodeWrite(1, xm::kLed.address, &led, 1, out);
  EXPECT_TRUE(Send(out).empty());        // level 1: no status for a write
  EXPECT_EQ(ReadValue(1, xm::kLed), 1);  // ...but reads answer
  dynamixel::EncodeWrite(1, xm::kStatusReturnLevel.address, std::array<std::uint8_t, 1>{0}.data(),
                         1, out);
  EXPECT_TRUE(Send(out).empty());
  dynamixel::EncodeRead(1, xm::kLed.address, 1, out);
  EXPECT_TRUE(Send(out).empty());    // level 0: reads are silent
  EXPECT_EQ(Send(ping).size(), 1u);  // Ping always answers
}

TEST_F(Bus, BusWatchdogStopsLocksGoalsAndClears) {
  VelocityModeTorqueOn(1);
  ASSERT_EQ(Write4(1, xm::kGoalVelocity.address, 50), 0);
  ASSERT_EQ(Write1(1, xm::kBusWatchdog.address, 5), 0);  // 100 ms
  plant::MotorOutput motor;
  Tick(servos_[0], motor, 0.05);
  EXPECT_GT(servos_[0].MotorCommand().velocity_target_rad_s, 1.0);
  EXPECT_FALSE(servos_[0].watchdog_error());
  Tick(servos_[0], motor, 0.06);  // 110 ms without an instruction
  EXPECT_TRUE(servos_[0].watchdog_error());
  EXPECT_EQ(servos_[0].MotorCommand().velocity_target_rad_s, 0.0);
  EXPECT_EQ(ReadValue(1, xm::kBusWatchdog), 0xFF);  // reads -1
  EXPECT_EQ(Write4(1, xm::kGoalVelocity.address, 150),
            static_cast<std::uint8_t>(StatusError::kDataRangeError));
  EXPECT_EQ(Write1(1, xm::kBusWatchdog.address, 5),
            static_cast<std::uint8_t>(StatusError::kDataRangeError));
  ASSERT_EQ(Write1(1, xm::kBusWatchdog.address, 0), 0);
  EXPECT_FALSE(servos_[0].watchdog_error());
  EXPECT_EQ(Write4(1, xm::kGoalVelocity.address, 150), 0);
  Tick(servos_[0], motor, 0.001);
  EXPECT_NEAR(servos_[0].MotorCommand().velocity_target_rad_s, xm::VelocityRadS(150), 1e-9);
  // Servo 2 never had torque on: its watchdog never ran.
  EXPECT_FALSE(servos_[1].watchdog_error());
}

TEST_F(Bus, WatchdogIsFedByAnyInstructionForTheServo) {
  VelocityModeTorqueOn(1);
  ASSERT_EQ(Write1(1, xm::kBusWatchdog.address, 5), 0);
  plant::MotorOutput motor;
  PacketBuffer sync_read;
  const std::uint8_t ids[2] = {1, 2};
  dynamixel::EncodeSyncRead(xm::kStateBlockAddress, xm::kStateBlockSize, ids, 2, sync_read);
  for (int i = 0; i < 10; ++i) {
    Tick(servos_[0], motor, 0.05);
    Send(sync_read);
  }
  EXPECT_FALSE(servos_[0].watchdog_error());
}

TEST_F(Bus, NoMotionWithTorqueOff) {
  ASSERT_EQ(Write1(1, xm::kOperatingMode.address, xm::kVelocityMode), 0);
  ASSERT_EQ(Write4(1, xm::kGoalVelocity.address, 200), 0);
  plant::MotorOutput motor;
  Tick(servos_[0], motor, 0.01);
  const plant::MotorInput command = servos_[0].MotorCommand();
  EXPECT_FALSE(command.torque_enabled);
  EXPECT_EQ(command.velocity_target_rad_s, 0.0);
}

TEST_F(Bus, OperatingModeChangeResetsProfileAndGoals) {
  ASSERT_EQ(Write4(1, xm::kProfileAcceleration.address, 100), 0);
  ASSERT_EQ(Write4(1, xm::kProfileVelocity.address, 100), 0);
  ASSERT_EQ(WriteError(1, xm::kGoalCurrent.address, {0x10, 0x00}), 0);
  ASSERT_EQ(Write1(1, xm::kOperatingMode.address, xm::kVelocityMode), 0);
  EXPECT_EQ(ReadValue(1, xm::kProfileAcceleration), 0);
  EXPECT_EQ(ReadValue(1, xm::kProfileVelocity), 0);
  EXPECT_EQ(ReadValue(1, xm::kGoalCurrent), 1193);
  EXPECT_EQ(ReadValue(1, xm::kGoalPwm), 885);
  EXPECT_EQ(Write1(1, xm::kOperatingMode.address, 2),
            static_cast<std::uint8_t>(StatusError::kDataRangeError));
}

TEST_F(Bus, ProfileAccelerationRampsTheTrajectory) {
  VelocityModeTorqueOn(1);
  ASSERT_EQ(Write4(1, xm::kProfileAcceleration.address, 20), 0);  // 7.49 rad/s^2
  ASSERT_EQ(Write4(1, xm::kGoalVelocity.address, 300), 0);        // 7.19 rad/s
  plant::MotorOutput motor;
  Tick(servos_[0], motor, 0.5);
  const double accel = 20 * 214.577 * 2.0 * xm::kPi / 3600.0;
  EXPECT_NEAR(servos_[0].MotorCommand().velocity_target_rad_s, 0.5 * accel, 1e-6);
  // t1 = 64 x 300 / 20 ms = 960 ms to the goal.
  Tick(servos_[0], motor, 0.47);
  EXPECT_NEAR(servos_[0].MotorCommand().velocity_target_rad_s, xm::VelocityRadS(300), 1e-9);
}

TEST_F(Bus, OverloadShutsDownUntilReboot) {
  VelocityModeTorqueOn(1);
  plant::MotorOutput stalled;
  stalled.stall_current_ma = 2300.0;
  stalled.current_ma = 2350.0;
  stalled.temperature_c = 40.0;
  Tick(servos_[0], stalled, 1.9);
  EXPECT_EQ(servos_[0].hardware_error(), 0);
  Tick(servos_[0], stalled, 0.2);
  EXPECT_EQ(servos_[0].hardware_error(), xm::kOverloadError);
  EXPECT_FALSE(servos_[0].torque_enabled());
  EXPECT_FALSE(servos_[0].MotorCommand().torque_enabled);
  // The alert bit rides on every status, whatever the instruction.
  PacketBuffer ping;
  dynamixel::EncodePing(1, ping);
  auto replies = Send(ping);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].error, dynamixel::kAlertBit);
  EXPECT_EQ(Write1(1, xm::kTorqueEnable.address, 1),
            dynamixel::kAlertBit | static_cast<std::uint8_t>(StatusError::kResultFail));
  PacketBuffer reboot;
  dynamixel::EncodeReboot(1, reboot);
  replies = Send(reboot);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(servos_[0].hardware_error(), 0);
  EXPECT_EQ(Write1(1, xm::kTorqueEnable.address, 1), 0);
  // EEPROM survived the reboot.
  EXPECT_EQ(ReadValue(1, xm::kOperatingMode), xm::kVelocityMode);
}

TEST_F(Bus, RebootBringsPresentPositionBackWithinOneTurn) {
  plant::MotorOutput motor;
  motor.position_rad = 5000 * xm::kRadPerPositionUnit;
  Tick(servos_[0], motor, 0.001);
  EXPECT_EQ(ReadValue(1, xm::kPresentPosition), 5000);
  PacketBuffer reboot;
  dynamixel::EncodeReboot(1, reboot);
  Send(reboot);
  Tick(servos_[0], motor, 0.001);
  EXPECT_EQ(ReadValue(1, xm::kPresentPosition), 5000 - 4096);
}

TEST_F(Bus, SyncReadAnswersInOrderAndStopsAtAMissingId) {
  PacketBuffer out;
  const std::uint8_t ids[3] = {2, 1, 2};
  dynamixel::EncodeSyncRead(xm::kStateBlockAddress, xm::kStateBlockSize, ids, 2, out);
  auto replies = Send(out);
  ASSERT_EQ(replies.size(), 2u);
  EXPECT_EQ(replies[0].id, 2);
  EXPECT_EQ(replies[1].id, 1);
  EXPECT_EQ(replies[0].param_count, xm::kStateBlockSize);
  const std::uint8_t broken[3] = {1, 7, 2};
  dynamixel::EncodeSyncRead(xm::kStateBlockAddress, xm::kStateBlockSize, broken, 3, out);
  replies = Send(out);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].id, 1);
}

TEST_F(Bus, SyncWriteSetsBothAndStaysSilent) {
  VelocityModeTorqueOn(1);
  VelocityModeTorqueOn(2);
  std::uint8_t data[8];
  dynamixel::PutU32(data, 100);
  dynamixel::PutU32(data + 4, static_cast<std::uint32_t>(-100));
  const std::uint8_t ids[2] = {1, 2};
  PacketBuffer out;
  dynamixel::EncodeSyncWrite(xm::kGoalVelocity.address, 4, ids, data, 2, out);
  EXPECT_TRUE(Send(out).empty());
  EXPECT_EQ(ReadValue(1, xm::kGoalVelocity), 100);
  EXPECT_EQ(ReadValue(2, xm::kGoalVelocity), -100);
  // Beyond the limit: refused without a word (no status for a sync write).
  dynamixel::PutU32(data, 900);
  dynamixel::EncodeSyncWrite(xm::kGoalVelocity.address, 4, ids, data, 2, out);
  EXPECT_TRUE(Send(out).empty());
  EXPECT_EQ(ReadValue(1, xm::kGoalVelocity), 100);
}

TEST_F(Bus, FastSyncReadReplyMatchesTheWorkedPacket) {
  const std::uint8_t errors[3] = {0, 0, 0};
  const std::uint8_t ids[3] = {3, 7, 4};
  std::uint8_t data[12];
  dynamixel::PutU32(data, 166);
  dynamixel::PutU32(data + 4, 2079);
  dynamixel::PutU32(data + 8, 1023);
  PacketBuffer out;
  ASSERT_TRUE(EncodeFastSyncReadReply(errors, ids, data, 3, 4, out));
  const auto expected = Hex({0xFF, 0xFF, 0xFD, 0x00, 0xFE, 0x19, 0x00, 0x55, 0x00, 0x03, 0xA6,
                             0x00, 0x00, 0x00, 0x84, 0x08, 0x00, 0x07, 0x1F, 0x08, 0x00, 0x00,
                             0x16, 0xCA, 0x00, 0x04, 0xFF, 0x03, 0x00, 0x00, 0xD1, 0x9E});
  EXPECT_EQ(std::vector<std::uint8_t>(out.data(), out.data() + out.size), expected);
}

TEST_F(Bus, FastSyncReadThroughTheEndpointParsesWithTheDriver) {
  plant::MotorOutput motor;
  motor.position_rad = 1234 * xm::kRadPerPositionUnit;
  Tick(servos_[1], motor, 0.001);
  PacketBuffer out;
  const std::uint8_t ids[2] = {1, 2};
  dynamixel::EncodeFastSyncRead(xm::kStateBlockAddress, xm::kStateBlockSize, ids, 2, out);
  const Packet instruction = Decode(out);
  ASSERT_EQ(endpoint_.Handle(instruction, now_ns_), 1u);
  Decoder decoder;
  decoder.ExpectUnstuffedNext();
  decoder.Feed(endpoint_.reply(0).packet.data(), endpoint_.reply(0).packet.size);
  Packet reply;
  ASSERT_TRUE(decoder.Next(reply));
  dynamixel::FastReplyEntry entries[2];
  ASSERT_TRUE(dynamixel::ParseFastSyncReadReply(reply, xm::kStateBlockSize, entries, 2));
  EXPECT_EQ(entries[0].id, 1);
  EXPECT_EQ(entries[1].id, 2);
  EXPECT_EQ(static_cast<std::int32_t>(dynamixel::GetU32(entries[1].data + 6)), 1234);
}

TEST_F(Bus, RegWriteActionAndFactoryReset) {
  PacketBuffer out;
  dynamixel::EncodeAction(1, out);
  auto replies = Send(out);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].error, static_cast<std::uint8_t>(StatusError::kInstructionError));
  const std::uint8_t led = 1;
  dynamixel::EncodeRegWrite(1, xm::kLed.address, &led, 1, out);
  ASSERT_EQ(Send(out).size(), 1u);
  EXPECT_EQ(ReadValue(1, xm::kRegisteredInstruction), 1);
  EXPECT_EQ(ReadValue(1, xm::kLed), 0);
  dynamixel::EncodeAction(1, out);
  replies = Send(out);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].error, 0);
  EXPECT_EQ(ReadValue(1, xm::kLed), 1);

  ASSERT_EQ(Write1(2, xm::kReturnDelayTime.address, 0), 0);
  ASSERT_EQ(Write1(2, xm::kTorqueEnable.address, 1), 0);
  dynamixel::EncodeFactoryReset(2, 0x01, out);
  replies = Send(out);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].error, static_cast<std::uint8_t>(StatusError::kAccessError));
  ASSERT_EQ(Write1(2, xm::kTorqueEnable.address, 0), 0);
  replies = Send(out);
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].error, 0);
  EXPECT_EQ(ReadValue(2, xm::kReturnDelayTime), 250);  // back to the default, ID kept
}

TEST_F(Bus, ControlTableDefaultsFollowTheFactSheet) {
  EXPECT_EQ(ReadValue(1, xm::kModelNumberEntry), 1030);
  EXPECT_EQ(ReadValue(1, xm::kReturnDelayTime), 250);
  EXPECT_EQ(ReadValue(1, xm::kOperatingMode), xm::kPositionMode);
  EXPECT_EQ(ReadValue(1, xm::kVelocityLimit), 330);
  EXPECT_EQ(ReadValue(1, xm::kCurrentLimit), 1193);
  EXPECT_EQ(ReadValue(1, xm::kShutdown), 0x34);
  EXPECT_EQ(ReadValue(1, xm::kStatusReturnLevel), 2);
  EXPECT_EQ(ReadValue(1, xm::kBaudRate), 3);
  EXPECT_EQ(ReadValue(1, xm::kTorqueEnable), 0);
}

}  // namespace
}  // namespace tentacle::dynamixel_sim
