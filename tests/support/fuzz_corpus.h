// What the fuzz replay tests share (cmake/Fuzzing.cmake, docs/fuzzing.md): an input of a seeded
// corpus, the mutations that make "mutated" inputs from valid ones, and the checks every replay
// test runs: the corpus is reproducible and holds the kinds it should, every input passes the
// fuzz entry, and with TENTACLE_FUZZ_CORPUS_OUT=DIR the corpus is written there as the starting
// corpus of a fuzzing run.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <string_view>
#include <vector>

namespace tentacle::testing {

struct CorpusInput {
  std::string kind;       ///< valid, mutated, refused, garbage, ...
  std::string bytes;      ///< the first two bytes steer the fuzz entry; the rest is the stream
  std::size_t units = 0;  ///< valid inputs: the frames or packets they hold
};

/// One to four edits after the two steering bytes: a bit flipped, the rest cut off, a byte
/// dropped, doubled or inserted; and, when `false_header` is given, that inserted too.
std::string Mutate(std::string bytes, std::mt19937& rng, std::string_view false_header = {});

using CorpusMaker = std::function<std::vector<CorpusInput>()>;
using FuzzEntry = int (*)(const std::uint8_t*, std::size_t);

/// Two calls of `make` give the same bytes, `size` inputs, `kinds` of each kind.
void ExpectReproducible(const CorpusMaker& make, std::size_t size,
                        const std::map<std::string, int>& kinds);
/// Every input returns 0 from the fuzz entry (and does not crash it).
void ExpectEveryInputPasses(const std::vector<CorpusInput>& corpus, FuzzEntry entry);
/// Writes the corpus as files into $TENTACLE_FUZZ_CORPUS_OUT; skips the test when it is unset.
void WriteCorpusIfAsked(const std::vector<CorpusInput>& corpus);

}  // namespace tentacle::testing
