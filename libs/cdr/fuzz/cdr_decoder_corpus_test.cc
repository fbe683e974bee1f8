// Replays a fixed, seeded corpus through the CDR decoder fuzz entry in every build: real samples of
// every topic type serialized by their generated PubSubTypes (random headers, Health with random
// endpoint and metric counts), the same mutated (bit flips, cuts, dropped, doubled and inserted
// bytes) or cut short, our IDL files with a payload of theirs (the IDL mode), those mutated, and
// garbage. With TENTACLE_FUZZ_CORPUS_OUT=DIR it also writes the corpus there (target
// cdr_decoder_fuzz_seed_corpus). The checks and mutations are those of every replay test
// (tests/support/fuzz_corpus.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "fuzz_corpus.h"
#include "idl_files.h"
#include "tentacle/cdr/decoder.h"
#include "tentacle/transport/msg_traits.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace tentacle::cdr {
namespace {

constexpr std::uint32_t kSeed = 0xCD12;
using Input = tentacle::testing::CorpusInput;
using tentacle::testing::Mutate;

// The schema the fuzz entry decodes mode bytes below 0x80 with, in the same order.
Schema TopicSchema() {
  Schema s;
  s.Parse(testing::ReadIdl("header"), "header.idl");
  for (const auto& name : testing::TopicIdlFiles()) s.Parse(testing::ReadIdl(name), name);
  return s;
}

template <typename T>
std::string Serialize(T& sample) {
  typename transport::MsgTraits<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  type.serialize(&sample, &payload);
  return std::string(reinterpret_cast<const char*>(payload.data), payload.length);
}

template <typename T>
std::string Sample(std::mt19937& rng, std::string* type_name) {
  T sample;
  std::string id;
  for (std::uint32_t i = rng() % 64; i > 0; --i) id += static_cast<char>('a' + rng() % 26);
  sample.header().source_id(id.c_str());
  sample.header().sequence_number(rng());
  sample.header().source_time_ns(static_cast<std::int64_t>(rng()) << 20);
  sample.header().origin_time_ns(static_cast<std::int64_t>(rng()) << 20);
  if constexpr (std::is_same_v<T, msg::Health>) {
    sample.endpoints().resize(rng() % 8);
    for (auto& e : sample.endpoints()) e.topic("tentacle/emg/raw");
    sample.metrics().resize(rng() % 4);
  }
  typename transport::MsgTraits<T>::PubSubType type;
  *type_name = type.getName();
  return Serialize(sample);
}

// A sample of the n-th topic type, with its mode byte for the fuzz entry.
std::string Valid(std::mt19937& rng, int n, const std::vector<std::string>& structs) {
  std::string name, payload;
  switch (n % 12) {
    case 0:
      payload = Sample<msg::EmgFrame>(rng, &name);
      break;
    case 1:
      payload = Sample<msg::EmgEnvelope>(rng, &name);
      break;
    case 2:
      payload = Sample<msg::Activation>(rng, &name);
      break;
    case 3:
      payload = Sample<msg::VelocityCommand>(rng, &name);
      break;
    case 4:
      payload = Sample<msg::MotorState>(rng, &name);
      break;
    case 5:
      payload = Sample<msg::ContactEvent>(rng, &name);
      break;
    case 6:
      payload = Sample<msg::TentacleState>(rng, &name);
      break;
    case 7:
      payload = Sample<msg::TactorCommand>(rng, &name);
      break;
    case 8:
      payload = Sample<msg::TactorState>(rng, &name);
      break;
    case 9:
      payload = Sample<msg::CalibrationRequest>(rng, &name);
      break;
    case 10:
      payload = Sample<msg::CalibrationState>(rng, &name);
      break;
    default:
      payload = Sample<msg::Health>(rng, &name);
      break;
  }
  const auto at = std::find(structs.begin(), structs.end(), name) - structs.begin();
  return std::string(1, static_cast<char>(at)) + payload;
}

std::vector<Input> MakeCorpus() {
  std::mt19937 rng(kSeed);
  const std::vector<std::string> structs = TopicSchema().StructNames();
  std::vector<Input> corpus;
  for (int i = 0; i < 240; ++i) corpus.push_back({"valid", Valid(rng, i, structs), 1});
  for (int i = 0; i < 240; ++i) {
    corpus.push_back({"mutated", Mutate(corpus[static_cast<std::size_t>(i)].bytes, rng), 0});
  }
  for (int i = 0; i < 120; ++i) {
    std::string bytes = corpus[static_cast<std::size_t>(i)].bytes;
    bytes.resize(std::uniform_int_distribution<std::size_t>(1, bytes.size() - 1)(rng));
    corpus.push_back({"truncated", bytes, 0});
  }
  const auto& files = testing::TopicIdlFiles();
  for (std::size_t i = 0; i < files.size(); ++i) {
    // Mode 0x80: the IDL text, a NUL, a payload to decode as each struct it defines.
    const std::string payload = Valid(rng, static_cast<int>(i), structs).substr(1);
    corpus.push_back({"idl", "\x80" + testing::ResolvedIdl(files[i]) + '\0' + payload, 0});
  }
  for (int i = 0; i < 120; ++i) {
    const std::size_t from =
        corpus.size() - files.size() + static_cast<std::size_t>(i) % files.size();
    const std::string bytes = corpus[from].bytes;
    corpus.push_back({"idl_mutated", Mutate(bytes, rng), 0});
  }
  for (int i = 0; i < 100; ++i) {
    Input input{"garbage", std::string(1, static_cast<char>(rng() & 0xFF)), 0};
    for (int k = std::uniform_int_distribution<int>(0, 400)(rng); k > 0; --k) {
      input.bytes += static_cast<char>(rng() & 0xFF);
    }
    corpus.push_back(input);
  }
  return corpus;
}

TEST(CdrDecoderFuzzReplay, CorpusIsFixedAndHasEveryKind) {
  tentacle::testing::ExpectReproducible(MakeCorpus, 828,
                                        {{"valid", 240},
                                         {"mutated", 240},
                                         {"truncated", 120},
                                         {"idl", 8},
                                         {"idl_mutated", 120},
                                         {"garbage", 100}});
}

TEST(CdrDecoderFuzzReplay, ValidInputsDecodeAndTruncatedOnesDoNot) {
  const Schema schema = TopicSchema();
  const auto structs = schema.StructNames();
  for (const Input& input : MakeCorpus()) {
    if (input.kind != "valid" && input.kind != "truncated") continue;
    Decoder decoder(schema, structs.at(static_cast<std::uint8_t>(input.bytes[0])));
    std::vector<Cell> row;
    const auto* data = reinterpret_cast<const std::uint8_t*>(input.bytes.data()) + 1;
    if (input.kind == "valid") {
      EXPECT_NO_THROW(decoder.Decode(data, input.bytes.size() - 1, row)) << decoder.type_name();
      EXPECT_GT(row.size(), 4u);
    } else {
      EXPECT_THROW(decoder.Decode(data, input.bytes.size() - 1, row), DecodeError);
    }
  }
}

TEST(CdrDecoderFuzzReplay, EveryInputPassesTheFuzzEntry) {
  tentacle::testing::ExpectEveryInputPasses(MakeCorpus(), LLVMFuzzerTestOneInput);
}

TEST(CdrDecoderFuzzReplay, WritesTheCorpusWhenAsked) {
  tentacle::testing::WriteCorpusIfAsked(MakeCorpus());
}

}  // namespace
}  // namespace tentacle::cdr
