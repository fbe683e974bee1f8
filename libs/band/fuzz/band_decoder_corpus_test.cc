// Replays a fixed, seeded corpus through the band fuzz entry in every build: valid streams of
// every message type, the same streams mutated (bit flips, cut, dropped, doubled and inserted
// bytes), intact frames the decoder must refuse (right CRC, wrong content: a fuzzer rarely
// forges a CRC), and garbage. With TENTACLE_FUZZ_CORPUS_OUT=DIR it also writes the corpus there as
// the starting corpus of a fuzzing run (target band_decoder_fuzz_seed_corpus).
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "tentacle/band/protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace tentacle::band {
namespace {

constexpr std::uint32_t kSeed = 0x7AC7;

struct Input {
  std::string kind;  // valid, mutated, refused, garbage
  std::string bytes;
  std::size_t frames = 0;  // valid inputs: frames it holds
};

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

std::string Mutate(std::string bytes, std::mt19937& rng) {
  auto pick = [&](std::size_t lo, std::size_t hi) {
    return std::uniform_int_distribution<std::size_t>(lo, hi)(rng);
  };
  const std::size_t edits = pick(1, 4);
  for (std::size_t e = 0; e < edits && bytes.size() > 3; ++e) {
    const std::size_t at = pick(2, bytes.size() - 1);  // keep the two config bytes
    switch (pick(0, 4)) {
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
      default:
        bytes.insert(at, 1, static_cast<char>(pick(0, 255)));
        break;
    }
  }
  return bytes;
}

std::vector<Input> MakeCorpus() {
  std::mt19937 rng(kSeed);
  auto config = [&] {
    return std::string{static_cast<char>(rng() & 0xFF), static_cast<char>(rng() & 0xFF)};
  };
  std::vector<Input> corpus;
  for (int i = 0; i < 300; ++i) {
    Input input{"valid", config(), std::uniform_int_distribution<std::size_t>(1, 10)(rng)};
    for (std::size_t f = 0; f < input.frames; ++f) input.bytes += RandomFrame(rng);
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
  const auto corpus = MakeCorpus();
  const auto again = MakeCorpus();
  ASSERT_EQ(corpus.size(), 818u);
  std::map<std::string, int> kinds;
  for (std::size_t i = 0; i < corpus.size(); ++i) {
    ++kinds[corpus[i].kind];
    ASSERT_EQ(corpus[i].bytes, again[i].bytes) << "the corpus must be reproducible, input " << i;
  }
  EXPECT_EQ(kinds["valid"], 300);
  EXPECT_EQ(kinds["mutated"], 300);
  EXPECT_EQ(kinds["refused"], 18);
  EXPECT_EQ(kinds["garbage"], 200);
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
    EXPECT_EQ(messages, input.frames) << input.bytes;
  }
}

TEST(BandDecoderFuzzReplay, EveryInputPassesTheFuzzEntry) {
  for (const Input& input : MakeCorpus()) {
    EXPECT_EQ(LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.bytes.data()),
                                     input.bytes.size()),
              0);
  }
}

TEST(BandDecoderFuzzReplay, WritesTheCorpusWhenAsked) {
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
}  // namespace tentacle::band
