// The synthesiser's random numbers: random::Xoshiro256 (xoshiro256** seeded through splitmix64)
// with independent streams per seed, and Gaussian deviates by the Box-Muller transform. Not
// <random>: the standard distributions may differ between library versions, and the same seed
// must give a byte-identical stream wherever the simulator is built.
#pragma once

#include <cstdint>

#include "tentacle/random/xoshiro256.h"

namespace tentacle::board {

class Rng {
 public:
  /// `stream` selects an independent sequence for the same seed (one per channel and purpose).
  explicit Rng(std::uint64_t seed, std::uint64_t stream = 0);

  std::uint64_t NextU64() { return generator_.Next(); }
  /// Uniform in [0, 1), 53 random bits.
  double Uniform() { return generator_.Uniform(); }
  /// Standard normal.
  double Gaussian();

 private:
  random::Xoshiro256 generator_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace tentacle::board
