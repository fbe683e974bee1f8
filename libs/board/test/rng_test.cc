// The synthesiser's seeded generator: repeatable, independent streams, sane moments. (Its filters
// are libs/dsp's, tested there.)
#include <gtest/gtest.h>

#include <cmath>

#include "tentacle/board/random.h"

namespace tentacle::board {
namespace {

TEST(Rng, RepeatableAndStreamsDiffer) {
  Rng a(5), b(5), c(5, 1), d(6);
  for (int i = 0; i < 100; ++i) {
    const auto x = a.NextU64();
    EXPECT_EQ(x, b.NextU64());
    EXPECT_NE(x, c.NextU64());
    EXPECT_NE(x, d.NextU64());
  }
}

TEST(Rng, UniformAndGaussianMoments) {
  Rng rng(11);
  const int n = 200000;
  double su = 0, sg = 0, sg2 = 0, sg4 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    su += u;
    const double g = rng.Gaussian();
    sg += g;
    sg2 += g * g;
    sg4 += g * g * g * g;
  }
  EXPECT_NEAR(su / n, 0.5, 0.005);
  EXPECT_NEAR(sg / n, 0.0, 0.01);
  EXPECT_NEAR(sg2 / n, 1.0, 0.01);
  EXPECT_NEAR(sg4 / n, 3.0, 0.1);  // kurtosis of a normal
}

}  // namespace
}  // namespace tentacle::board
