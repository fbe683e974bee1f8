// The band's logic (band_device.h, run by the firmware and the simulator) with a fake clock:
// acks carry the whole state, the heartbeat rule, refusals, replies that are never answered, and
// the wrap of the millisecond counter.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "band_device.h"
#include "tentacle/band/protocol.h"

namespace tentacle::band {
namespace {

class BandDeviceTest : public ::testing::Test {
 protected:
  void SetUp() override { band_device_init(&device_, 3, 200, now_ms_); }

  // Feeds `bytes` at the current time; returns the replies, decoded.
  std::vector<Message> Send(const std::string& bytes) {
    std::vector<Message> replies;
    for (char c : bytes) {
      char reply[BAND_FRAME_CAPACITY];
      const std::size_t size = band_device_on_byte(&device_, static_cast<std::uint8_t>(c), now_ms_,
                                                   reply, sizeof(reply));
      for (std::size_t i = 0; i < size; ++i) {
        Message m;
        if (host_.Push(static_cast<std::uint8_t>(reply[i]), m) == Decoder::Result::kMessage) {
          replies.push_back(m);
        }
      }
    }
    return replies;
  }
  std::vector<Message> Send(const Message& m) {
    Frame frame;
    EXPECT_TRUE(Encode(m, frame));
    return Send(std::string(frame.text()));
  }
  std::vector<Message> Set(std::uint16_t seq, std::vector<std::uint8_t> intensity) {
    return Send(MakeSet(seq, intensity.data(), intensity.size()));
  }
  std::vector<std::uint8_t> Intensities() const {
    return {device_.intensity, device_.intensity + device_.tactors};
  }

  std::uint32_t now_ms_ = 1000;
  band_device device_{};
  Decoder host_;
};

TEST_F(BandDeviceTest, QueryTellsTactorsTimeoutAndVersion) {
  const auto replies = Send(MakeQuery(4));
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_TRUE(SameMessage(replies[0], MakeInfo(4, 3, 200, kProtocolVersion)))
      << Describe(replies[0]);
}

TEST_F(BandDeviceTest, SetIsTheWholePatternAndTheAckShowsIt) {
  auto replies = Set(1, {255, 128, 64});
  ASSERT_EQ(replies.size(), 1u);
  const std::uint8_t all[] = {255, 128, 64};
  EXPECT_TRUE(SameMessage(replies[0], MakeAck(1, 0, all, 3))) << Describe(replies[0]);
  // Naming only tactor 1 turns 2 and 3 off: a lost command cannot leave one running.
  replies = Set(2, {200});
  const std::uint8_t one[] = {200, 0, 0};
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_TRUE(SameMessage(replies[0], MakeAck(2, 0, one, 3))) << Describe(replies[0]);
  EXPECT_EQ(Intensities(), (std::vector<std::uint8_t>{200, 0, 0}));
  replies = Send(MakeAllOff(3));
  EXPECT_EQ(Intensities(), (std::vector<std::uint8_t>{0, 0, 0}));
  EXPECT_EQ(device_.commands, 3u);
}

TEST_F(BandDeviceTest, MoreTactorsThanTheBandHasIsRefusedAndChangesNothing) {
  Set(1, {10, 20, 30});
  const auto replies = Set(9, {1, 2, 3, 4});
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_TRUE(SameMessage(replies[0], MakeError(Issue::kBadValue, 9))) << Describe(replies[0]);
  EXPECT_EQ(Intensities(), (std::vector<std::uint8_t>{10, 20, 30}));
}

TEST_F(BandDeviceTest, HeartbeatLapseTurnsEverythingOffExactlyAtTheTimeout) {
  Set(1, {255, 255, 255});
  now_ms_ += 199;
  EXPECT_EQ(band_device_tick(&device_, now_ms_), 0);
  EXPECT_EQ(band_device_ms_until_timeout(&device_, now_ms_), 1);
  now_ms_ += 1;
  EXPECT_EQ(band_device_tick(&device_, now_ms_), 1);
  EXPECT_EQ(Intensities(), (std::vector<std::uint8_t>{0, 0, 0}));
  EXPECT_EQ(band_device_ms_until_timeout(&device_, now_ms_), -1);  // nothing left to guard
  EXPECT_EQ(band_device_tick(&device_, now_ms_ + 500), 0);         // counted once
  // The next ack tells the host the band had gone off by itself.
  const auto replies = Send(MakeHeartbeat(2));
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_EQ(replies[0].timeouts, 1);
  EXPECT_EQ(replies[0].intensity[0], 0);
}

TEST_F(BandDeviceTest, EveryValidCommandRestartsTheTimer) {
  Set(1, {255});
  now_ms_ += 150;
  Send(MakeHeartbeat(2));
  now_ms_ += 150;  // 300 ms after the set, 150 after the heartbeat
  EXPECT_EQ(band_device_tick(&device_, now_ms_), 0);
  now_ms_ += 49;
  Send(MakeQuery(3));
  now_ms_ += 199;
  EXPECT_EQ(band_device_tick(&device_, now_ms_), 0);
  EXPECT_EQ(device_.intensity[0], 255);
  now_ms_ += 1;
  EXPECT_EQ(band_device_tick(&device_, now_ms_), 1);
}

TEST_F(BandDeviceTest, DamagedFramesAreAnsweredButAreNoHeartbeat) {
  Set(1, {255});
  now_ms_ += 150;
  auto replies = Send("$H,2*0000\r\n");  // wrong CRC
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_TRUE(SameMessage(replies[0], MakeError(Issue::kBadChecksum))) << Describe(replies[0]);
  now_ms_ += 50;
  EXPECT_EQ(band_device_tick(&device_, now_ms_), 1);
  // Truncation and overlong lines get their own codes; garbage gets no answer at all.
  replies = Send("$S,3,25$H,4*AAAA\r\n");
  ASSERT_EQ(replies.size(), 2u);
  EXPECT_TRUE(SameMessage(replies[0], MakeError(Issue::kTruncated))) << Describe(replies[0]);
  EXPECT_TRUE(SameMessage(replies[1], MakeError(Issue::kBadChecksum))) << Describe(replies[1]);
  replies = Send("\r\n" + std::string(100, 'x') + "\r\n");
  EXPECT_TRUE(replies.empty());
  replies = Send("$" + std::string(100, 'x') + "\r\n");
  ASSERT_EQ(replies.size(), 1u);
  EXPECT_TRUE(SameMessage(replies[0], MakeError(Issue::kOverlong))) << Describe(replies[0]);
  EXPECT_EQ(device_.refusals, 4u);
}

TEST_F(BandDeviceTest, RepliesArriveAtTheBandAreNeverAnswered) {
  // A line looped back to the band must not make it talk to itself forever.
  const std::uint8_t ack[] = {1, 2, 3};
  EXPECT_TRUE(Send(MakeAck(1, 0, ack, 3)).empty());
  EXPECT_TRUE(Send(MakeInfo(1, 3, 200)).empty());
  EXPECT_TRUE(Send(MakeError(Issue::kBadChecksum)).empty());
  EXPECT_EQ(device_.commands, 0u);
}

TEST_F(BandDeviceTest, TimeoutWorksAcrossTheWrapOfTheMillisecondCounter) {
  now_ms_ = 0xFFFFFFA0u;  // 96 ms before the wrap
  band_device_init(&device_, 3, 200, now_ms_);
  Set(1, {255});
  now_ms_ += 199;  // wraps to 103
  EXPECT_LT(now_ms_, 200u);
  EXPECT_EQ(band_device_tick(&device_, now_ms_), 0);
  EXPECT_EQ(band_device_ms_until_timeout(&device_, now_ms_), 1);
  now_ms_ += 1;
  EXPECT_EQ(band_device_tick(&device_, now_ms_), 1);
}

}  // namespace
}  // namespace tentacle::band
