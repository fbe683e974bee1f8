// Replays a fixed, seeded corpus through the fuzz target's property (frame_fuzz.h), so what the
// libFuzzer target checks in Clang builds is checked in every build: valid streams, bit flips,
// truncations, splices, garbage and pure noise.
#include <gtest/gtest.h>

#include <vector>

#include "tentacle/board/frame.h"
#include "tentacle/board/frame_fuzz.h"
#include "tentacle/board/random.h"

namespace tentacle::board {
namespace {

using Bytes = std::vector<std::uint8_t>;

void AppendRandomFrame(Rng& rng, std::uint32_t& seq, Bytes& out) {
  FrameHeader header;
  header.channel_count = 1 + static_cast<int>(rng.NextU64() % 16);
  header.samples_per_channel =
      rng.NextU64() % 4 == 0 ? 1 + static_cast<int>(rng.NextU64() % 16) : 1;
  header.adc_bits = 1 + static_cast<int>(rng.NextU64() % 16);
  header.flags = static_cast<std::uint8_t>(rng.NextU64());
  header.seq = seq;
  seq += static_cast<std::uint32_t>(header.samples_per_channel);
  if (rng.NextU64() % 10 == 0) seq += static_cast<std::uint32_t>(rng.NextU64() % 5);  // a gap
  std::vector<std::uint16_t> samples(kMaxSamples);
  for (auto& s : samples) {
    s = static_cast<std::uint16_t>(rng.NextU64() & ((1u << header.adc_bits) - 1u));
  }
  FrameBuffer buffer;
  ASSERT_TRUE(EncodeFrame(header, samples.data(), buffer));
  out.insert(out.end(), buffer.bytes.begin(),
             buffer.bytes.begin() + static_cast<long>(buffer.size));
}

Bytes MakeInput(Rng& rng, int kind) {
  Bytes input = {static_cast<std::uint8_t>(rng.NextU64())};  // chunking seed
  std::uint32_t seq = static_cast<std::uint32_t>(rng.NextU64());
  const int frames = 1 + static_cast<int>(rng.NextU64() % 12);
  for (int i = 0; i < frames; ++i) {
    if (kind >= 3 && rng.NextU64() % 2 == 0) {
      const std::size_t garbage = rng.NextU64() % 30;
      for (std::size_t g = 0; g < garbage; ++g) {
        const std::uint64_t r = rng.NextU64();
        input.push_back(r % 3 == 0 ? kSync0 : r % 3 == 1 ? kSync1 : static_cast<std::uint8_t>(r));
      }
    }
    AppendRandomFrame(rng, seq, input);
  }
  if (kind == 1 || kind == 4) {  // bit flips
    const int flips = 1 + static_cast<int>(rng.NextU64() % 6);
    for (int f = 0; f < flips && input.size() > 1; ++f) {
      input[1 + rng.NextU64() % (input.size() - 1)] ^=
          static_cast<std::uint8_t>(1u << (rng.NextU64() % 8));
    }
  }
  if (kind == 2 || kind == 4) {  // cut pieces out: truncated frames and splices
    const int cuts = 1 + static_cast<int>(rng.NextU64() % 4);
    for (int c = 0; c < cuts && input.size() > 3; ++c) {
      const std::size_t at = 1 + rng.NextU64() % (input.size() - 2);
      const std::size_t length = std::min<std::size_t>(1 + rng.NextU64() % 40, input.size() - at);
      input.erase(input.begin() + static_cast<long>(at),
                  input.begin() + static_cast<long>(at + length));
    }
  }
  if (kind == 5) {  // pure noise
    input.resize(1 + rng.NextU64() % 3000);
    for (auto& b : input) b = static_cast<std::uint8_t>(rng.NextU64());
  }
  return input;
}

TEST(BoardFrameFuzzCorpus, PropertyHoldsOnASeededCorpus) {
  Rng rng(0xB0A2D);
  for (int i = 0; i < 3000; ++i) {
    const Bytes input = MakeInput(rng, i % 6);
    const std::string error = CheckFrameDecoder(input.data(), input.size());
    ASSERT_EQ(error, "") << "input " << i << " (kind " << i % 6 << ", " << input.size()
                         << " bytes)";
  }
}

TEST(BoardFrameFuzzCorpus, EdgeInputs) {
  EXPECT_EQ(CheckFrameDecoder(nullptr, 0), "");
  const std::uint8_t one = 0xA5;
  EXPECT_EQ(CheckFrameDecoder(&one, 1), "");
  const Bytes syncs(5000, kSync0);
  EXPECT_EQ(CheckFrameDecoder(syncs.data(), syncs.size()), "");
  Bytes pairs;
  for (int i = 0; i < 3000; ++i) pairs.insert(pairs.end(), {kSync0, kSync1});
  EXPECT_EQ(CheckFrameDecoder(pairs.data(), pairs.size()), "");
}

}  // namespace
}  // namespace tentacle::board
