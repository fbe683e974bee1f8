// Replays a fixed, seeded corpus through the Dynamixel fuzz entry in every build: streams of
// valid packets (every instruction the stack sends, status packets, Fast Sync Read replies,
// parameters that need stuffing), the same streams mutated (bit flips, cut, dropped, doubled
// and inserted bytes, false headers), and garbage. With TENTACLE_FUZZ_CORPUS_OUT=DIR it also
// writes the corpus there (target dynamixel_decoder_fuzz_seed_corpus).
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "fuzz_corpus.h"
#include "tentacle/dynamixel/protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace tentacle::dynamixel {
namespace {

constexpr std::uint32_t kSeed = 0xD1A2;

// Kinds: valid (units = the packets it holds), mutated, garbage.
using Input = testing::CorpusInput;

std::string Bytes(const PacketBuffer& buffer) {
  return {reinterpret_cast<const char*>(buffer.data()), buffer.size};
}

// A Fast Sync Read reply of `count` servos with `length` data bytes each, as a servo chain sends
// it: [ERR ID DATA CRC] per servo inside one status packet from the broadcast ID.
std::string FastSyncReply(std::mt19937& rng, std::size_t count, std::size_t length) {
  std::vector<std::uint8_t> params;
  for (std::size_t k = 0; k < count; ++k) {
    if (k > 0) {
      params.push_back(0);  // the previous servo's CRC, two bytes
      params.push_back(0);
      params.push_back(static_cast<std::uint8_t>(rng() % 2 == 0 ? 0 : 0x80));  // ERR
    }
    params.push_back(static_cast<std::uint8_t>(1 + k));  // ID
    for (std::size_t i = 0; i < length; ++i)
      params.push_back(static_cast<std::uint8_t>(rng() % 0xF0));
  }
  PacketBuffer out;
  EncodeStatus(kBroadcastId, 0, params.data(), params.size(), out);
  return Bytes(out);
}

std::string RandomPacket(std::mt19937& rng) {
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  const auto id = static_cast<std::uint8_t>(pick(0, 252));
  std::vector<std::uint8_t> data(static_cast<std::size_t>(pick(0, 24)));
  for (auto& b : data) b = static_cast<std::uint8_t>(pick(0, 255));
  if (pick(0, 3) == 0 && data.size() >= 4) {  // parameters that need stuffing
    data[0] = 0xFF;
    data[1] = 0xFF;
    data[2] = 0xFD;
    data[3] = static_cast<std::uint8_t>(pick(0, 1) == 0 ? 0x00 : 0xFD);
  }
  const std::uint8_t ids[] = {1, 2, 3, 4};
  PacketBuffer out;
  switch (pick(0, 9)) {
    case 0:
      EncodePing(id, out);
      break;
    case 1:
      EncodeRead(id, 132, 4, out);
      break;
    case 2:
      EncodeWrite(id, 104, data.data(), data.size(), out);
      break;
    case 3:
      EncodeSyncRead(132, 4, ids, 2, out);
      break;
    case 4:
      EncodeFastSyncRead(126, 10, ids, 4, out);
      break;
    case 5: {
      std::uint8_t block[8];
      for (auto& b : block) b = static_cast<std::uint8_t>(pick(0, 255));
      EncodeSyncWrite(104, 4, ids, block, 2, out);
      break;
    }
    case 6:
      EncodeStatus(id, static_cast<std::uint8_t>(pick(0, 7) | (pick(0, 1) << 7)), data.data(),
                   data.size(), out);
      break;
    case 7:
      return FastSyncReply(rng, static_cast<std::size_t>(pick(1, 4)),
                           static_cast<std::size_t>(pick(1, 8)));
    case 8:
      EncodeReboot(id, out);
      break;
    default:
      EncodeClearMultiTurn(id, out);
      break;
  }
  return Bytes(out);
}

std::vector<Input> MakeCorpus() {
  std::mt19937 rng(kSeed);
  std::vector<Input> corpus;
  for (int i = 0; i < 300; ++i) {
    // Control bytes: stuffed decoding (bit 7 clear) for most, so packets re-encode; chunk seed.
    Input input{"valid",
                {static_cast<char>(rng() & 0x7F), static_cast<char>(rng() & 0xFF)},
                std::uniform_int_distribution<std::size_t>(1, 8)(rng)};
    for (std::size_t p = 0; p < input.units; ++p) input.bytes += RandomPacket(rng);
    corpus.push_back(input);
  }
  for (int i = 0; i < 300; ++i) {
    std::string bytes =
        testing::Mutate(corpus[static_cast<std::size_t>(i)].bytes, rng, "\xFF\xFF\xFD");
    if (i % 3 == 0) bytes[0] = static_cast<char>(bytes[0] | 0x80);  // some unstuffed packets
    if (i % 10 == 0) {
      // A status packet without its ERR byte: right CRC, so only a seed reaches that check.
      PacketBuffer broken;
      EncodePacket(static_cast<std::uint8_t>(i), Instruction::kStatus, nullptr, 0, broken);
      bytes += Bytes(broken);
    }
    corpus.push_back({"mutated", bytes, 0});
  }
  for (int i = 0; i < 200; ++i) {
    Input input{"garbage", {static_cast<char>(rng() & 0xFF), static_cast<char>(rng() & 0xFF)}, 0};
    const int n = std::uniform_int_distribution<int>(0, 3000)(rng);
    for (int k = 0; k < n; ++k) {
      // Half uniform bytes, half from the header alphabet so false headers abound.
      const auto r = static_cast<std::uint32_t>(rng());
      input.bytes += i % 2 == 0 ? static_cast<char>(r & 0xFF) : "\xFF\xFD\x00\x55\x01\xFE"[r % 6];
    }
    corpus.push_back(input);
  }
  return corpus;
}

TEST(DynamixelDecoderFuzzReplay, CorpusIsFixedAndHasEveryKind) {
  testing::ExpectReproducible(MakeCorpus, 800,
                              {{"valid", 300}, {"mutated", 300}, {"garbage", 200}});
}

TEST(DynamixelDecoderFuzzReplay, ValidInputsHoldTheirPackets) {
  Decoder decoder;
  Packet packet;
  for (const Input& input : MakeCorpus()) {
    if (input.kind != "valid") continue;
    decoder.Reset();
    ASSERT_EQ(decoder.Feed(reinterpret_cast<const std::uint8_t*>(input.bytes.data()) + 2,
                           input.bytes.size() - 2),
              input.bytes.size() - 2);
    std::size_t packets = 0;
    while (decoder.Next(packet)) ++packets;
    EXPECT_EQ(packets, input.units);
    EXPECT_EQ(decoder.buffered(), 0u);
  }
}

TEST(DynamixelDecoderFuzzReplay, EveryInputPassesTheFuzzEntry) {
  testing::ExpectEveryInputPasses(MakeCorpus(), LLVMFuzzerTestOneInput);
}

TEST(DynamixelDecoderFuzzReplay, WritesTheCorpusWhenAsked) {
  testing::WriteCorpusIfAsked(MakeCorpus());
}

}  // namespace
}  // namespace tentacle::dynamixel
