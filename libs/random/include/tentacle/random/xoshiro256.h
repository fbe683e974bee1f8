// The simulators' own uniform random numbers: xoshiro256** (Blackman and Vigna) with its state
// expanded from a 64-bit seed by splitmix64. Written here rather than taken from <random> because
// the standard distributions may differ between library versions, and the same seed must give a
// byte-identical stream wherever a simulator is built. Deviates of other distributions are the
// users' (board::Rng, plant::Random), each with its own pinned convention.
#pragma once

#include <array>
#include <cstdint>

namespace tentacle::random {

/// One step of splitmix64: advances `state` and returns the next output.
std::uint64_t SplitMix64(std::uint64_t& state);

class Xoshiro256 {
 public:
  /// The four state words are the first four splitmix64 outputs from `seed`.
  explicit Xoshiro256(std::uint64_t seed);

  std::uint64_t Next();
  /// Uniform in [0, 1), the top 53 bits of Next().
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

 private:
  std::array<std::uint64_t, 4> s_{};
};

}  // namespace tentacle::random
