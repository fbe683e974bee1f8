// The synthesiser's building blocks: filter design (-3 dB at the cut-off, the right slopes) and
// the seeded generator (repeatable, independent streams, sane moments).
#include <gtest/gtest.h>

#include <cmath>

#include "tentacle/board/biquad.h"
#include "tentacle/board/random.h"

namespace tentacle::board {
namespace {

TEST(Biquad, ButterworthSectionsHaveTheirCutOffAndSlope) {
  const double rate = 1000.0;
  const Biquad low = DesignLowPass(100.0, rate, ButterworthQ(2, 0));
  EXPECT_NEAR(ButterworthQ(2, 0), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(low.GainAt(0.0, rate), 1.0, 1e-12);
  EXPECT_NEAR(low.GainAt(100.0, rate), std::sqrt(0.5), 1e-9);
  EXPECT_LT(low.GainAt(400.0, rate), 0.05);
  const Biquad high = DesignHighPass(20.0, rate, ButterworthQ(2, 0));
  EXPECT_NEAR(high.GainAt(20.0, rate), std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(high.GainAt(499.999, rate), 1.0, 1e-6);
  EXPECT_LT(high.GainAt(5.0, rate), 0.07);
  // A 4th-order cascade is -3 dB at the cut-off as a whole.
  const double q0 = ButterworthQ(4, 0), q1 = ButterworthQ(4, 1);
  EXPECT_NEAR(q0, 1.3066, 1e-4);
  EXPECT_NEAR(q1, 0.5412, 1e-4);
  const double gain = DesignLowPass(450.0, rate, q0).GainAt(450.0, rate) *
                      DesignLowPass(450.0, rate, q1).GainAt(450.0, rate);
  EXPECT_NEAR(gain, std::sqrt(0.5), 1e-9);
}

TEST(Biquad, ProcessMatchesTheDesignedGain) {
  const double rate = 1000.0;
  Biquad section = DesignLowPass(50.0, rate, 0.5);
  double peak = 0.0;
  for (int n = 0; n < 4000; ++n) {
    const double y = section.Process(std::sin(2.0 * 3.14159265358979 * 120.0 * n / rate));
    if (n > 2000) peak = std::max(peak, std::abs(y));
  }
  EXPECT_NEAR(peak, section.GainAt(120.0, rate), 2e-3);
}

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
