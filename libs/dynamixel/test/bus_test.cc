// Bus transactions against a scripted servo on the master side of a pseudo-terminal: a late
// reply to an earlier instruction is skipped, not taken as this one's; an error status is an
// answer whatever its length; a reply that never comes names what was skipped.
#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <thread>
#include <vector>

#include "tentacle/dynamixel/bus.h"
#include "tentacle/serial/pty.h"

namespace tentacle::dynamixel {
namespace {

using std::chrono::milliseconds;

// Waits for one instruction on the master side, then writes `replies` back to back.
void ServeOnce(int master_fd, const std::vector<PacketBuffer>& replies) {
  Decoder decoder;
  Packet instruction;
  std::uint8_t chunk[256];
  while (!decoder.Next(instruction)) {
    pollfd fd{master_fd, POLLIN, 0};
    ASSERT_EQ(poll(&fd, 1, 2000), 1) << "no instruction arrived";
    const ssize_t n = read(master_fd, chunk, sizeof(chunk));
    ASSERT_GT(n, 0);
    decoder.Feed(chunk, static_cast<std::size_t>(n));
  }
  std::vector<std::uint8_t> bytes;
  for (const auto& r : replies) bytes.insert(bytes.end(), r.data(), r.data() + r.size);
  ASSERT_EQ(write(master_fd, bytes.data(), bytes.size()), static_cast<ssize_t>(bytes.size()));
}

PacketBuffer Status(std::uint8_t id, std::uint8_t error, std::vector<std::uint8_t> params) {
  PacketBuffer b;
  EncodeStatus(id, error, params.data(), params.size(), b);
  return b;
}

class BusTest : public ::testing::Test {
 protected:
  serial::Pty pty_;
  Bus bus_{serial::SerialPort(pty_.slave_path(), 1'000'000), std::chrono::milliseconds(50)};
};

TEST_F(BusTest, LateReplyOfAnEarlierInstructionIsSkipped) {
  // The servo's reply to a timed-out Sync Read (10 bytes) arrives just before the answer to
  // this Read of 4 bytes.
  std::thread servo(ServeOnce, pty_.master_fd(),
                    std::vector<PacketBuffer>{Status(1, 0, std::vector<std::uint8_t>(10, 0xAA)),
                                              Status(1, 0, {1, 2, 3, 4})});
  std::uint8_t out[4] = {};
  bus_.Read(1, 132, 4, out);
  servo.join();
  EXPECT_EQ(out[0], 1);
  EXPECT_EQ(out[3], 4);
  EXPECT_EQ(bus_.stats().stale_replies, 1u);
}

TEST_F(BusTest, AnErrorStatusIsTheAnswerWhateverItsLength) {
  std::thread servo(ServeOnce, pty_.master_fd(),
                    std::vector<PacketBuffer>{Status(1, 0x04, {})});  // Data Range Error
  std::uint8_t out[4] = {};
  try {
    bus_.Read(1, 132, 4, out);
    ADD_FAILURE() << "an error status must throw";
  } catch (const BusError& error) {
    EXPECT_EQ(error.kind(), BusError::Kind::kStatus);
  }
  servo.join();
  EXPECT_EQ(bus_.stats().stale_replies, 0u);
}

TEST_F(BusTest, OnlyAStaleReplyIsATimeoutThatSaysWhatWasSkipped) {
  std::thread servo(ServeOnce, pty_.master_fd(),
                    std::vector<PacketBuffer>{Status(2, 0, std::vector<std::uint8_t>(10, 0))});
  std::uint8_t out[3] = {};
  try {
    bus_.Read(2, 144, 3, out);
    ADD_FAILURE() << "a reply that never comes must throw";
  } catch (const BusError& error) {
    EXPECT_EQ(error.kind(), BusError::Kind::kTimeout);
    EXPECT_NE(std::string(error.what()).find("a reply with 10 parameters skipped, expected 3"),
              std::string::npos)
        << error.what();
  }
  servo.join();
}

TEST_F(BusTest, SyncReadTakesEachServosAnswerPastAStaleOne) {
  std::thread servo(ServeOnce, pty_.master_fd(),
                    std::vector<PacketBuffer>{Status(1, 0, {9}), Status(1, 0, {1, 1}),
                                              Status(2, 0x80, {2, 2})});  // 2: alert bit
  const std::uint8_t ids[2] = {1, 2};
  std::uint8_t out[4] = {};
  std::uint8_t errors[2] = {};
  bus_.SyncRead(126, 2, ids, 2, out, errors);
  servo.join();
  EXPECT_EQ(out[0], 1);
  EXPECT_EQ(out[2], 2);
  EXPECT_EQ(errors[1], 0x80);
  EXPECT_EQ(bus_.stats().stale_replies, 1u);
}

}  // namespace
}  // namespace tentacle::dynamixel
