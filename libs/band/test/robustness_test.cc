// The decoder against a hostile line, seeded: random garbage between frames, frames cut short,
// 1-, 2- and 3-bit flips (never accepted as another message), long random streams, and a pty that
// closes mid-frame (a clear error, then the open frame is reported truncated).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "fake_band.h"
#include "tentacle/band/driver.h"
#include "tentacle/band/protocol.h"
#include "tentacle/serial/pty.h"
#include "tentacle/serial/serial_port.h"

namespace tentacle::band {
namespace {

constexpr std::uint32_t kSeed = 20240605;

Message RandomMessage(std::mt19937& rng) {
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> count(1, static_cast<int>(kMaxTactors));
  std::uniform_int_distribution<int> seq(0, 65535);
  std::uint8_t intensity[kMaxTactors];
  for (auto& v : intensity) v = static_cast<std::uint8_t>(byte(rng));
  const auto s = static_cast<std::uint16_t>(seq(rng));
  switch (std::uniform_int_distribution<int>(0, 6)(rng)) {
    case 0:
      return MakeSet(s, intensity, static_cast<std::size_t>(count(rng)));
    case 1:
      return MakeHeartbeat(s);
    case 2:
      return MakeAllOff(s);
    case 3:
      return MakeQuery(s);
    case 4:
      return MakeAck(s, static_cast<std::uint16_t>(seq(rng)), intensity,
                     static_cast<std::size_t>(count(rng)));
    case 5:
      return MakeInfo(s, static_cast<std::size_t>(count(rng)), 200);
    default:
      return MakeError(Issue::kBadChecksum, s);
  }
}

std::string Text(const Message& m) {
  Frame frame;
  EXPECT_TRUE(Encode(m, frame));
  return std::string(frame.text());
}

struct Decoded {
  std::vector<Message> messages;
  std::size_t issues = 0;
};

Decoded DecodeAll(Decoder& decoder, const std::string& bytes) {
  Decoded out;
  for (char c : bytes) {
    Message m;
    switch (decoder.Push(static_cast<std::uint8_t>(c), m)) {
      case Decoder::Result::kMessage:
        out.messages.push_back(m);
        break;
      case Decoder::Result::kIssue:
        ++out.issues;
        break;
      case Decoder::Result::kNothing:
        break;
    }
  }
  return out;
}

TEST(BandRobustness, EveryFrameSurvivesRandomGarbageBetweenFrames) {
  std::mt19937 rng(kSeed);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> garbage_length(0, 80);
  std::vector<Message> sent;
  std::string stream;
  for (int i = 0; i < 2000; ++i) {
    // Any bytes at all, '$' and '\n' included: the next '$' of a real frame resets the decoder.
    const int n = garbage_length(rng);
    for (int k = 0; k < n; ++k) stream += static_cast<char>(byte(rng));
    sent.push_back(RandomMessage(rng));
    stream += Text(sent.back());
  }
  Decoder decoder;
  const Decoded got = DecodeAll(decoder, stream);
  ASSERT_EQ(got.messages.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    ASSERT_TRUE(SameMessage(got.messages[i], sent[i])) << i << ": " << Describe(got.messages[i]);
  }
  EXPECT_GT(decoder.garbage_bytes(), 10000u);
  EXPECT_GT(got.issues, 1000u);
}

TEST(BandRobustness, TruncatedFramesAreReportedAndTheNextOneDecodes) {
  std::mt19937 rng(kSeed + 1);
  Decoder decoder;
  std::size_t expected = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::string cut = Text(RandomMessage(rng));
    // Cut before the '\n': the frame stays open until the next '$'.
    const auto keep = std::uniform_int_distribution<std::size_t>(1, cut.size() - 2)(rng);
    const Message next = RandomMessage(rng);
    const Decoded got = DecodeAll(decoder, cut.substr(0, keep) + Text(next));
    ASSERT_EQ(got.messages.size(), 1u) << cut.substr(0, keep);
    EXPECT_TRUE(SameMessage(got.messages[0], next));
    EXPECT_EQ(decoder.last_issue(), Issue::kTruncated);
    ++expected;
  }
  EXPECT_EQ(decoder.issues(Issue::kTruncated), expected);
}

TEST(BandRobustness, BitFlipsAreNeverAcceptedAsAnotherMessage) {
  std::mt19937 rng(kSeed + 2);
  std::size_t rejected = 0;
  std::size_t trials = 0;
  for (int flips = 1; flips <= 3; ++flips) {
    for (int i = 0; i < 5000; ++i) {
      const Message m = RandomMessage(rng);
      std::string bytes = Text(m);
      std::vector<std::size_t> bits;
      while (static_cast<int>(bits.size()) < flips) {
        const auto bit = std::uniform_int_distribution<std::size_t>(0, bytes.size() * 8 - 1)(rng);
        if (std::find(bits.begin(), bits.end(), bit) == bits.end()) bits.push_back(bit);
      }
      for (std::size_t bit : bits) {
        bytes[bit / 8] = static_cast<char>(bytes[bit / 8] ^ (1 << (bit % 8)));
      }
      // A following good frame must still come through, whatever the flips did to the line.
      const Message after = MakeHeartbeat(static_cast<std::uint16_t>(i));
      Decoder decoder;
      const Decoded got = DecodeAll(decoder, bytes + Text(after));
      ++trials;
      ASSERT_FALSE(got.messages.empty());
      ASSERT_TRUE(SameMessage(got.messages.back(), after));
      for (std::size_t k = 0; k + 1 < got.messages.size(); ++k) {
        // A flip that leaves the frame valid (a hex letter turned lowercase, '\r' turned '\n')
        // must leave the message itself unchanged.
        ASSERT_TRUE(SameMessage(got.messages[k], m))
            << flips << " flips accepted as " << Describe(got.messages[k]) << " from "
            << Describe(m);
      }
      if (got.messages.size() == 1) ++rejected;
    }
  }
  // Nearly all flips land in the text; flips in "\r\n" may leave the frame itself valid.
  EXPECT_GT(rejected, trials * 9 / 10);
}

TEST(BandRobustness, RandomStreamsNeverCrashAndCountersAddUp) {
  std::mt19937 rng(kSeed + 3);
  std::uniform_int_distribution<int> byte(0, 255);
  // Bytes drawn mostly from the frame alphabet, so the decoder reaches every state.
  const std::string alphabet = "$*,\r\n0123456789ABCDEFSHOQAIEZ";
  std::uniform_int_distribution<std::size_t> pick(0, alphabet.size() - 1);
  Decoder decoder;
  std::uint64_t messages = 0;
  std::uint64_t issues = 0;
  for (int i = 0; i < 2'000'000; ++i) {
    const auto b = byte(rng) < 200 ? static_cast<std::uint8_t>(alphabet[pick(rng)])
                                   : static_cast<std::uint8_t>(byte(rng));
    Message m;
    const auto result = decoder.Push(b, m);
    if (result == Decoder::Result::kMessage) {
      ++messages;
      Frame frame;
      ASSERT_TRUE(Encode(m, frame)) << Describe(m);  // whatever decodes is a valid message
    }
    if (result == Decoder::Result::kIssue) ++issues;
  }
  std::uint64_t by_kind = 0;
  for (std::size_t k = 1; k < kIssueCount; ++k) by_kind += decoder.issues(static_cast<Issue>(k));
  EXPECT_EQ(by_kind, issues);
  EXPECT_EQ(decoder.messages(), messages);
  EXPECT_GT(issues, 10000u);
}

TEST(BandRobustness, PtyClosedMidFrameIsAClearErrorAndTheFrameIsTruncated) {
  auto pty = std::make_unique<serial::Pty>();
  serial::SerialPort port(pty->device_path(), kDefaultBaud);
  const std::string half = "$A,7,0,255,1";
  ASSERT_EQ(::write(pty->master_fd(), half.data(), half.size()), static_cast<ssize_t>(half.size()));
  Decoder decoder;
  std::uint8_t buffer[64];
  std::size_t got = 0;
  while (got < half.size()) {
    const std::size_t n = port.Read(buffer, sizeof(buffer), std::chrono::milliseconds(500));
    ASSERT_GT(n, 0u);
    for (std::size_t i = 0; i < n; ++i) {
      Message m;
      EXPECT_EQ(decoder.Push(buffer[i], m), Decoder::Result::kNothing);
    }
    got += n;
  }
  pty.reset();  // the band goes away mid-frame
  try {
    port.Read(buffer, sizeof(buffer), std::chrono::milliseconds(1000));
    FAIL() << "read on a closed pty returned";
  } catch (const serial::SerialError& error) {
    EXPECT_NE(std::string(error.what()).find("disappeared"), std::string::npos) << error.what();
  }
  EXPECT_EQ(decoder.Flush(), Decoder::Result::kIssue);
  EXPECT_EQ(decoder.last_issue(), Issue::kTruncated);
}

TEST(BandRobustness, DriverSeesHalfAFrameThenTheBandVanishing) {
  testing::FakeBand band;
  DriverConfig config;
  config.device = band.device();
  Driver driver(config);
  band.set_silent(true);
  band.SendRaw("$A,3,0,25");
  band.Vanish();
  try {
    driver.Set({1});
    FAIL() << "Set on a vanished band returned";
  } catch (const BandError& error) {
    EXPECT_EQ(error.kind(), BandError::Kind::kVanished) << error.what();
  }
}

}  // namespace
}  // namespace tentacle::band
