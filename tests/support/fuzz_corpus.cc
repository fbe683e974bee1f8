#include "fuzz_corpus.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace tentacle::testing {

std::string Mutate(std::string bytes, std::mt19937& rng, std::string_view false_header) {
  auto pick = [&](std::size_t lo, std::size_t hi) {
    return std::uniform_int_distribution<std::size_t>(lo, hi)(rng);
  };
  const std::size_t edits = pick(1, 4);
  for (std::size_t e = 0; e < edits && bytes.size() > 3; ++e) {
    const std::size_t at = pick(2, bytes.size() - 1);  // keep the two steering bytes
    switch (pick(0, false_header.empty() ? 4 : 5)) {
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
        if (!false_header.empty()) {
          bytes.insert(at, false_header);
          break;
        }
        [[fallthrough]];
      default:
        bytes.insert(at, 1, static_cast<char>(pick(0, 255)));
        break;
    }
  }
  return bytes;
}

void ExpectReproducible(const CorpusMaker& make, std::size_t size,
                        const std::map<std::string, int>& kinds) {
  const auto corpus = make();
  const auto again = make();
  ASSERT_EQ(corpus.size(), size);
  ASSERT_EQ(again.size(), size);
  std::map<std::string, int> seen;
  for (std::size_t i = 0; i < corpus.size(); ++i) {
    ++seen[corpus[i].kind];
    ASSERT_EQ(corpus[i].bytes, again[i].bytes) << "the corpus must be reproducible, input " << i;
  }
  EXPECT_EQ(seen, kinds);
}

void ExpectEveryInputPasses(const std::vector<CorpusInput>& corpus, FuzzEntry entry) {
  for (std::size_t i = 0; i < corpus.size(); ++i) {
    EXPECT_EQ(entry(reinterpret_cast<const std::uint8_t*>(corpus[i].bytes.data()),
                    corpus[i].bytes.size()),
              0)
        << "input " << i << " (" << corpus[i].kind << ")";
  }
}

void WriteCorpusIfAsked(const std::vector<CorpusInput>& corpus) {
  const char* out = std::getenv("TENTACLE_FUZZ_CORPUS_OUT");
  if (out == nullptr) GTEST_SKIP() << "TENTACLE_FUZZ_CORPUS_OUT not set";
  std::filesystem::create_directories(out);
  for (std::size_t i = 0; i < corpus.size(); ++i) {
    std::ofstream file(std::filesystem::path(out) / (corpus[i].kind + "-" + std::to_string(i)),
                       std::ios::binary);
    file.write(corpus[i].bytes.data(), static_cast<std::streamsize>(corpus[i].bytes.size()));
    ASSERT_TRUE(file.good()) << out;
  }
}

}  // namespace tentacle::testing
