// Stream selection over random::Xoshiro256; Box-Muller Gaussians.
#include "tentacle/board/random.h"

#include <cmath>

namespace tentacle::board {

namespace {

constexpr double kTwoPi = 6.28318530717958647692;

// Mix the stream in before the generator expands the seed, so neighbouring streams share no
// state words.
std::uint64_t StreamSeed(std::uint64_t seed, std::uint64_t stream) {
  return random::SplitMix64(seed) ^ (stream * 0xD1B54A32D192ED03ull);
}

}  // namespace

Rng::Rng(std::uint64_t seed, std::uint64_t stream) : generator_(StreamSeed(seed, stream)) {}

double Rng::Gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // 1 - Uniform() lies in (0, 1], so the logarithm is finite.
  const double radius = std::sqrt(-2.0 * std::log(1.0 - Uniform()));
  const double angle = kTwoPi * Uniform();
  spare_ = radius * std::sin(angle);
  has_spare_ = true;
  return radius * std::cos(angle);
}

}  // namespace tentacle::board
