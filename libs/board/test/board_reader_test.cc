// The host reader over a real pty (the simulator's transport, in-process): frames through
// garbage, a timeout that is not an error, a board that goes silent, one that sends only junk,
// and one whose pty closes mid-frame. Every wait is bounded.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "tentacle/board/board_reader.h"
#include "tentacle/serial/pty.h"

namespace tentacle::board {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

void WriteAll(int fd, const std::vector<std::uint8_t>& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    ASSERT_GT(n, 0);
    done += static_cast<std::size_t>(n);
  }
}

std::vector<std::uint8_t> Frame1(std::uint32_t seq, std::uint16_t sample) {
  FrameHeader header;
  header.seq = seq;
  FrameBuffer buffer;
  EXPECT_TRUE(EncodeFrame(header, &sample, buffer));
  return {buffer.bytes.begin(), buffer.bytes.begin() + static_cast<long>(buffer.size)};
}

BoardReaderOptions Fast() {
  BoardReaderOptions options;
  options.silence_timeout = 150ms;
  options.startup_timeout = 300ms;
  return options;
}

TEST(BoardReader, ReadsFramesThroughGarbage) {
  serial::Pty pty;
  BoardReader reader(pty.device_path(), Fast());
  std::vector<std::uint8_t> bytes = {0x01, 0x02, 0xA5};
  for (std::uint32_t seq = 0; seq < 50; ++seq) {
    const auto frame = Frame1(seq, static_cast<std::uint16_t>(seq * 10));
    bytes.insert(bytes.end(), frame.begin(), frame.end());
  }
  WriteAll(pty.master_fd(), bytes);
  Frame frame;
  for (std::uint32_t seq = 0; seq < 50; ++seq) {
    ASSERT_TRUE(reader.Read(frame, 1s)) << seq;
    EXPECT_EQ(frame.header.seq, seq);
    EXPECT_EQ(frame.sample(0, 0), seq * 10);
  }
  EXPECT_EQ(reader.stats().garbage_bytes, 3u);
  EXPECT_EQ(reader.frames(), 50u);
}

TEST(BoardReader, ShortTimeoutIsNotAnError) {
  serial::Pty pty;
  BoardReader reader(pty.device_path(), Fast());
  Frame frame;
  const auto start = Clock::now();
  EXPECT_FALSE(reader.Read(frame, 20ms));
  const auto elapsed = Clock::now() - start;
  EXPECT_GE(elapsed, 15ms);
  EXPECT_LT(elapsed, 140ms);
}

TEST(BoardReader, SilentBoardIsReported) {
  serial::Pty pty;
  BoardReader reader(pty.device_path(), Fast());
  WriteAll(pty.master_fd(), Frame1(0, 1));
  Frame frame;
  ASSERT_TRUE(reader.Read(frame, 1s));
  const auto start = Clock::now();
  try {
    while (Clock::now() - start < 2s) reader.Read(frame, 10ms);
    FAIL() << "no silence reported";
  } catch (const BoardError& error) {
    EXPECT_EQ(error.kind(), BoardError::Kind::kSilent);
    EXPECT_NE(std::string(error.what()).find("silent"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find(pty.device_path()), std::string::npos);
  }
  const auto elapsed = Clock::now() - start;
  EXPECT_GE(elapsed, 140ms);
  EXPECT_LT(elapsed, 1s);
  // The board comes back: frames flow again.
  WriteAll(pty.master_fd(), Frame1(1, 2));
  ASSERT_TRUE(reader.Read(frame, 1s));
  EXPECT_EQ(frame.header.seq, 1u);
}

TEST(BoardReader, StartupGraceBeforeTheFirstFrame) {
  serial::Pty pty;
  BoardReader reader(pty.device_path(), Fast());
  Frame frame;
  const auto start = Clock::now();
  EXPECT_THROW(
      {
        while (Clock::now() - start < 2s) reader.Read(frame, 10ms);
      },
      BoardError);
  EXPECT_GE(Clock::now() - start, 290ms);
}

TEST(BoardReader, JunkOnlyIsSilenceWithTheReason) {
  serial::Pty pty;
  BoardReader reader(pty.device_path(), Fast());
  WriteAll(pty.master_fd(), Frame1(0, 1));
  Frame frame;
  ASSERT_TRUE(reader.Read(frame, 1s));
  auto damaged = Frame1(1, 1);
  damaged[13] ^= 0x40;
  const auto start = Clock::now();
  try {
    while (Clock::now() - start < 2s) {
      WriteAll(pty.master_fd(), damaged);
      reader.Read(frame, 5ms);
    }
    FAIL() << "no silence reported";
  } catch (const BoardError& error) {
    EXPECT_EQ(error.kind(), BoardError::Kind::kSilent);
    EXPECT_NE(std::string(error.what()).find("bad CRC"), std::string::npos) << error.what();
  }
  EXPECT_GT(reader.stats().bad_crcs, 5u);
}

TEST(BoardReader, PtyClosedMidFrameIsADisappearance) {
  auto pty = std::make_unique<serial::Pty>();
  BoardReader reader(pty->device_path(), Fast());
  const std::string path = pty->device_path();
  auto bytes = Frame1(0, 1);
  const auto second = Frame1(1, 2);
  bytes.insert(bytes.end(), second.begin(), second.begin() + 7);
  WriteAll(pty->master_fd(), bytes);
  Frame frame;
  ASSERT_TRUE(reader.Read(frame, 1s));
  // Let the partial frame reach the reader, then the "board" is unplugged.
  EXPECT_FALSE(reader.Read(frame, 30ms));
  pty.reset();
  const auto start = Clock::now();
  try {
    while (Clock::now() - start < 2s) reader.Read(frame, 10ms);
    FAIL() << "no disappearance reported";
  } catch (const BoardError& error) {
    EXPECT_EQ(error.kind(), BoardError::Kind::kDisappeared) << error.what();
    const std::string what = error.what();
    EXPECT_NE(what.find("disappeared"), std::string::npos) << what;
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("partial frame"), std::string::npos) << what;
  }
  EXPECT_LT(Clock::now() - start, 500ms);
  EXPECT_EQ(reader.stats().truncated, 1u);
  // Still an error, not a crash or a hang, when called again.
  EXPECT_THROW(reader.Read(frame, 10ms), BoardError);
}

TEST(BoardReader, MissingDeviceFailsToOpen) {
  try {
    BoardReader reader("/nonexistent/tentacle-board");
    FAIL();
  } catch (const BoardError& error) {
    EXPECT_EQ(error.kind(), BoardError::Kind::kOpenFailed);
    EXPECT_NE(std::string(error.what()).find("/nonexistent/tentacle-board"), std::string::npos);
  }
}

}  // namespace
}  // namespace tentacle::board
