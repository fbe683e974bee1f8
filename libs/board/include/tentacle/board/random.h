// The simulator's own random numbers: xoshiro256** seeded through splitmix64, and Gaussian
// deviates by the Box-Muller transform. Written here rather than taken from <random> because the
// standard distributions may differ between library versions, and the same seed must give a
// byte-identical stream wherever the simulator is built.
#pragma once

#include <cstdint>

namespace tentacle::board {

class Rng {
 public:
  /// `stream` selects an independent sequence for the same seed (one per channel and purpose).
  explicit Rng(std::uint64_t seed, std::uint64_t stream = 0);

  std::uint64_t NextU64();
  /// Uniform in [0, 1), 53 random bits.
  double Uniform();
  /// Standard normal.
  double Gaussian();

 private:
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace tentacle::board
