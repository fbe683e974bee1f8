// Replays a fixed, seeded corpus through the Foxglove client-message fuzz entry in every build:
// valid subscribes and unsubscribes (0..40 entries, ids across u32), every op of the spec this
// server refuses, the same with wrong types, missing fields, ids out of range and duplicated,
// mutated (bit flips, cuts, dropped, doubled and inserted bytes), cut short, deeply nested
// JSON, binary frames and garbage. With TENTACLE_FUZZ_CORPUS_OUT=DIR it also writes the corpus
// there (target web_protocol_fuzz_seed_corpus). The checks and mutations are those of every
// replay test (tests/support/fuzz_corpus.h).
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fuzz_corpus.h"
#include "tentacle/web/protocol.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace tentacle::web {
namespace {

constexpr std::uint32_t kSeed = 0xF0C5;
using Input = tentacle::testing::CorpusInput;
using nlohmann::json;

const char kText = '\0', kBinary = '\1';

std::uint32_t Id(std::mt19937& rng) {
  switch (rng() % 3) {
    case 0:
      return rng() % 16;
    case 1:
      return static_cast<std::uint32_t>(rng());
    default:
      return 0xFFFFFFFFu - rng() % 4;
  }
}

std::string Subscribe(std::mt19937& rng, std::size_t* count) {
  json list = json::array();
  *count = rng() % 41;
  for (std::size_t i = 0; i < *count; ++i) {
    list.push_back({{"id", static_cast<std::uint32_t>(i * 7 + 1)}, {"channelId", Id(rng)}});
  }
  return json{{"op", "subscribe"}, {"subscriptions", list}}.dump();
}

std::string Unsubscribe(std::mt19937& rng, std::size_t* count) {
  json ids = json::array();
  *count = rng() % 41;
  for (std::size_t i = 0; i < *count; ++i) ids.push_back(Id(rng));
  return json{{"op", "unsubscribe"}, {"subscriptionIds", ids}}.dump();
}

// A valid message made wrong in one place.
std::string Refusable(std::mt19937& rng) {
  const json bad_values[] = {json(-1),      json(4294967296LL), json(1.5),      json("7"),
                             json(nullptr), json::array({1}),   json::object(), json(true)};
  const json& bad = bad_values[rng() % 8];
  switch (rng() % 9) {
    case 0:
      return json{{"op", "subscribe"}, {"subscriptions", {{{"id", bad}, {"channelId", 1}}}}}.dump();
    case 1:
      return json{{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", bad}}}}}.dump();
    case 2:
      return json{{"op", "subscribe"}, {"subscriptions", bad}}.dump();
    case 3:
      return json{{"op", "unsubscribe"}, {"subscriptionIds", {1, bad}}}.dump();
    case 4:
      return json{{"op", bad}}.dump();
    case 5:
      return json{{"op", "subscribe"},
                  {"subscriptions", {{{"id", 3}, {"channelId", 1}}, {{"id", 3}, {"channelId", 2}}}}}
          .dump();
    case 6:
      return json{{"op", "subscribe"}}.dump();
    case 7:
      return bad.dump();
    default: {
      json many = json::array();
      for (int i = 0; i < 1100; ++i) many.push_back(i);
      return json{{"op", "unsubscribe"}, {"subscriptionIds", many}}.dump();
    }
  }
}

const char* const kRefusedOps[] = {"advertise",
                                   "unadvertise",
                                   "getParameters",
                                   "setParameters",
                                   "subscribeParameterUpdates",
                                   "unsubscribeParameterUpdates",
                                   "subscribeConnectionGraph",
                                   "unsubscribeConnectionGraph",
                                   "fetchAsset",
                                   "callService",
                                   "no such op"};

std::vector<Input> MakeCorpus() {
  std::mt19937 rng(kSeed);
  std::vector<Input> corpus;
  for (int i = 0; i < 150; ++i) {
    std::size_t count = 0;
    const std::string text = i % 2 == 0 ? Subscribe(rng, &count) : Unsubscribe(rng, &count);
    corpus.push_back({"valid", kText + text, count});
  }
  for (const char* op : kRefusedOps) {
    corpus.push_back(
        {"refused_op", kText + json{{"op", op}, {"channels", json::array()}}.dump(), 0});
  }
  for (int i = 0; i < 100; ++i) corpus.push_back({"refused", kText + Refusable(rng), 0});
  for (int i = 0; i < 200; ++i) {
    const std::string& from = corpus[static_cast<std::size_t>(i) % 150].bytes;
    corpus.push_back({"mutated", tentacle::testing::Mutate(from, rng, "{\"op\":"), 0});
  }
  for (int i = 0; i < 60; ++i) {
    std::string bytes = corpus[static_cast<std::size_t>(i)].bytes;
    bytes.resize(std::uniform_int_distribution<std::size_t>(1, bytes.size() - 1)(rng));
    corpus.push_back({"truncated", bytes, 0});
  }
  for (const int depth : {10, 1000, 20000}) {
    corpus.push_back(
        {"nested", kText + std::string(static_cast<std::size_t>(depth), '[') + "]", 0});
  }
  corpus.push_back({"oversized", kText + std::string(kMaxClientTextBytes + 1, ' '), 0});
  for (int i = 0; i < 40; ++i) {
    Input input{"binary", std::string(1, kBinary), 0};
    for (int k = std::uniform_int_distribution<int>(0, 64)(rng); k > 0; --k) {
      input.bytes += static_cast<char>(rng() & 0xFF);
    }
    corpus.push_back(input);
  }
  for (int i = 0; i < 60; ++i) {
    Input input{"garbage", std::string(1, kText), 0};
    for (int k = std::uniform_int_distribution<int>(0, 300)(rng); k > 0; --k) {
      input.bytes += static_cast<char>(rng() & 0xFF);
    }
    corpus.push_back(input);
  }
  return corpus;
}

TEST(WebProtocolFuzzReplay, CorpusIsFixedAndHasEveryKind) {
  tentacle::testing::ExpectReproducible(MakeCorpus, 625,
                                        {{"valid", 150},
                                         {"refused_op", 11},
                                         {"refused", 100},
                                         {"mutated", 200},
                                         {"truncated", 60},
                                         {"nested", 3},
                                         {"oversized", 1},
                                         {"binary", 40},
                                         {"garbage", 60}});
}

TEST(WebProtocolFuzzReplay, ValidInputsParseAndRefusedOnesDoNot) {
  for (const Input& input : MakeCorpus()) {
    const std::string_view text(input.bytes.data() + 1, input.bytes.size() - 1);
    if (input.kind == "valid") {
      const ClientRequest request = ParseClientText(text);
      const std::size_t n = std::holds_alternative<SubscribeRequest>(request)
                                ? std::get<SubscribeRequest>(request).subscriptions.size()
                                : std::get<UnsubscribeRequest>(request).subscription_ids.size();
      EXPECT_EQ(n, input.units) << text;
    } else if (input.kind == "refused" || input.kind == "refused_op" || input.kind == "truncated" ||
               input.kind == "oversized") {
      EXPECT_THROW(ParseClientText(text), ParseError) << input.kind << ": " << text;
    }
  }
}

TEST(WebProtocolFuzzReplay, EveryInputPassesTheFuzzEntry) {
  tentacle::testing::ExpectEveryInputPasses(MakeCorpus(), LLVMFuzzerTestOneInput);
}

TEST(WebProtocolFuzzReplay, WritesTheCorpusWhenAsked) {
  tentacle::testing::WriteCorpusIfAsked(MakeCorpus());
}

}  // namespace
}  // namespace tentacle::web
