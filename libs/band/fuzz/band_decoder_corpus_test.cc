// Replays a fixed, seeded corpus through the band fuzz entry in every build: valid streams of
// every message type, the same streams mutated (bit flips, cut, dropped, doubled and inserted
// bytes), intact frames the decoder must refuse (right CRC, wrong content: a fuzzer rarely
// forges a CRC), and garbage. With TENTACLE_FUZZ_CORPUS_OUT=DIR it also writes the corpus there as
// the starting corpus of a fuzzing run (target band_decoder_fuzz_seed_corpus). The checks and
// the mutations are those of every replay test (tests/support/fuzz_corpus.h).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "fuzz_corpus.h"
#include "tentacle/band/protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace tentacle::band {
namespace {

constexpr std::uint32_t kSeed = 0x7AC7;

// Kinds: valid (units = the frames it holds), mutated, refused, garbage.
using Input = testing::CorpusInput;
using testing::Mutate;

std::string RandomFrame(std::mt19937& rng) {
  auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  std::uint8_t intensity[kMaxTactors];
  for (auto& v : intensity) v = static_cast<std::uint8_t>(pick(0, 255));
  const auto seq = static_cast<std::uint16_t>(pick(0, 65535));
  const auto count = static_cast<std::size_t>(pick(1, 8));
  Message m;
  switch (pick(0, 7)) {
    case 0:
      m = MakeSet(seq, intensity, count);
      break;
    case 1:
      m = MakeHeartbeat(seq);
      break;
    case 2:
      m = MakeAllOff(seq);
      break;
    case 3:
      m = MakeQuery(seq);
      break;
    case 4:
      m = MakeAck(seq, static_cast<std::uint16_t>(pick(0, 65535)), intensity, count);
      break;
    case 5:
      m = MakeInfo(seq, count, static_cast<std::uint16_t>(pick(1, 65535)));
      break;
    case 6:
      m = MakeError(static_cast<Issue>(pick(1, 6)), seq);
      break;
    default:
      m = MakeError(static_cast<Issue>(pick(1, 6)));
      break;
  }
  Frame frame;
  Encode(m, frame);
  return std::string(frame.text());
}

std::vector<Input> MakeCorpus() {
  std::mt19937 rng(kSeed);
  auto config = [&] {
    return std::string{static_cast<char>(rng() & 0xFF), static_cast<char>(rng() & 0xFF)};
  };
  std::vector<Input> corpus;
  for (int i = 0; i < 300; ++i) {
    Input input{"valid", config(), std::uniform_int_distribution<std::size_t>(1, 10)(rng)};
    for (std::size_t f = 0; f < input.units; ++f) input.bytes += RandomFrame(rng);
    corpus.push_back(input);
  }
  for (int i = 0; i < 300; ++i) {
    corpus.push_back({"mutated", Mutate(corpus[static_cast<std::size_t>(i)].bytes, rng), 0});
  }
  // Right CRC, refused content: every reason of band_parse_payload().
  const char* refused[] = {"S,12,256",    "S,12",      "S,1,1,1,1,1,1,1,1,1,1",
                           "H,1,2",       "H,70000",   "Z,12",
                           "I,1,0,200,1", "I,1,3,0,1", "I,1,3",
                           "E,0",         "E,300",     "E,1,2,3",
                           "A,1,0",       "S,012,5",   "S,12,,5",
                           "s,1,5",       "S 1",       ""};
  for (const char* payload : refused) {
    const std::string text(payload);
    const std::uint16_t crc =
        Crc16(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    char hex[5];
    std::snprintf(hex, sizeof(hex), "%04X", crc);
    corpus.push_back({"refused", config() + "$" + text + "*" + hex + "\r\n" + RandomFrame(rng), 0});
  }
  const std::string alphabet = "$*,\r\n0123456789ABCDEFabcdefSHOQAIEZ";
  for (int i = 0; i < 200; ++i) {
    Input input{"garbage", config(), 0};
    const int n = std::uniform_int_distribution<int>(0, 400)(rng);
    for (int k = 0; k < n; ++k) {
      input.bytes +=
          i % 2 == 0 ? static_cast<char>(rng() & 0xFF) : alphabet[rng() % alphabet.size()];
    }
    corpus.push_back(input);
  }
  return corpus;
}

TEST(BandDecoderFuzzReplay, CorpusIsFixedAndHasEveryKind) {
  testing::ExpectReproducible(
      MakeCorpus, 818, {{"valid", 300}, {"mutated", 300}, {"refused", 18}, {"garbage", 200}});
}

TEST(BandDecoderFuzzReplay, ValidInputsHoldTheirFrames) {
  for (const Input& input : MakeCorpus()) {
    if (input.kind != "valid") continue;
    Decoder decoder;
    std::size_t messages = 0;
    for (std::size_t i = 2; i < input.bytes.size(); ++i) {
      Message m;
      const auto result = decoder.Push(static_cast<std::uint8_t>(input.bytes[i]), m);
      ASSERT_NE(result, Decoder::Result::kIssue) << input.bytes;
      if (result == Decoder::Result::kMessage) ++messages;
    }
    EXPECT_EQ(messages, input.units) << input.bytes;
  }
}

TEST(BandDecoderFuzzReplay, EveryInputPassesTheFuzzEntry) {
  testing::ExpectEveryInputPasses(MakeCorpus(), LLVMFuzzerTestOneInput);
}

TEST(BandDecoderFuzzReplay, WritesTheCorpusWhenAsked) { testing::WriteCorpusIfAsked(MakeCorpus()); }

}  // namespace
}  // namespace tentacle::band
