// Replays a fixed, seeded corpus through the Dynamixel fuzz entry in every build: streams of
// valid packets (every instruction the stack sends, status packets, Fast Sync Read replies,
// parameters that need stuffing), the same streams mutated (bit flips, cut, dropped, doubled
// and inserted bytes, false headers), and garbage. With TENTACLE_FUZZ_CORPUS_OUT=DIR it also
// writes the corpus there (target dynamixel_decoder_fuzz_seed_corpus).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "tentacle/dynamixel/protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace tentacle::dynamixel {
namespace {

constexpr std::uint32_t kSeed = 0xD1A2;

struct Input {
  std::string kind;  // valid, mutated, garbage
  std::string bytes;
  std::size_t packets = 0;  // valid inputs: packets it holds
};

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

std::string Mutate(std::string bytes, std::mt19937& rng) {
  auto pick = [&](std::size_t lo, std::size_t hi) {
    return std::uniform_int_distribution<std::size_t>(lo, hi)(rng);
  };
  const std::size_t edits = pick(1, 4);
  for (std::size_t e = 0; e < edits && bytes.size() > 3; ++e) {
    const std::size_t at = pick(2, bytes.size() - 1);  // keep the two control bytes
    switch (pick(0, 5)) {
      case 0:
        bytes[at] = static_cast<char>(bytes[at] ^ (1 << pick(0, 7)));
        break;
      case 1:
        bytes.resize(at);
        break;
      case 2:
        bytes.erase(at, 1);
        break;
      case 3:
        bytes.insert(at, 1, bytes[at]);
        break;
      case 4:
        bytes.insert(at, "\xFF\xFF\xFD", 3);
        break;  // a false header
      default:
        bytes.insert(at, 1, static_cast<char>(pick(0, 255)));
        break;
    }
  }
  return bytes;
}

std::vector<Input> MakeCorpus() {
  std::mt19937 rng(kSeed);
  std::vector<Input> corpus;
  for (int i = 0; i < 300; ++i) {
    // Control bytes: stuffed decoding (bit 7 clear) for most, so packets re-encode; chunk seed.
    Input input{"valid",
                {static_cast<char>(rng() & 0x7F), static_cast<char>(rng() & 0xFF)},
                std::uniform_int_distribution<std::size_t>(1, 8)(rng)};
    for (std::size_t p = 0; p < input.packets; ++p) input.bytes += RandomPacket(rng);
    corpus.push_back(input);
  }
  for (int i = 0; i < 300; ++i) {
    std::string bytes = Mutate(corpus[static_cast<std::size_t>(i)].bytes, rng);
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
  const auto corpus = MakeCorpus();
  const auto again = MakeCorpus();
  ASSERT_EQ(corpus.size(), 800u);
  std::map<std::string, int> kinds;
  for (std::size_t i = 0; i < corpus.size(); ++i) {
    ++kinds[corpus[i].kind];
    ASSERT_EQ(corpus[i].bytes, again[i].bytes) << "the corpus must be reproducible, input " << i;
  }
  EXPECT_EQ(kinds["valid"], 300);
  EXPECT_EQ(kinds["mutated"], 300);
  EXPECT_EQ(kinds["garbage"], 200);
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
    EXPECT_EQ(packets, input.packets);
    EXPECT_EQ(decoder.buffered(), 0u);
  }
}

TEST(DynamixelDecoderFuzzReplay, EveryInputPassesTheFuzzEntry) {
  for (const Input& input : MakeCorpus()) {
    EXPECT_EQ(LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.bytes.data()),
                                     input.bytes.size()),
              0);
  }
}

TEST(DynamixelDecoderFuzzReplay, WritesTheCorpusWhenAsked) {
  const char* out = std::getenv("TENTACLE_FUZZ_CORPUS_OUT");
  if (out == nullptr) GTEST_SKIP() << "TENTACLE_FUZZ_CORPUS_OUT not set";
  std::filesystem::create_directories(out);
  const auto corpus = MakeCorpus();
  for (std::size_t i = 0; i < corpus.size(); ++i) {
    std::ofstream file(std::filesystem::path(out) / (corpus[i].kind + "-" + std::to_string(i)),
                       std::ios::binary);
    file.write(corpus[i].bytes.data(), static_cast<std::streamsize>(corpus[i].bytes.size()));
    ASSERT_TRUE(file.good()) << out;
  }
}

}  // namespace
}  // namespace tentacle::dynamixel
