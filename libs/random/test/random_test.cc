// The generator's stream is pinned: seeded simulator runs (scenarios, recorded traces) depend on
// these exact numbers.
#include <gtest/gtest.h>

#include "tentacle/random/xoshiro256.h"

namespace tentacle::random {
namespace {

TEST(Xoshiro256, StreamIsPinned) {
  Xoshiro256 rng(0);
  EXPECT_EQ(rng.Next(), 0x99ec5f36cb75f2b4ull);
  EXPECT_EQ(rng.Next(), 0xbf6e1f784956452aull);
  EXPECT_EQ(rng.Next(), 0x1a5f849d4933e6e0ull);
  EXPECT_EQ(Xoshiro256(2024).Uniform(), 0.055792889110163335);
}

TEST(Xoshiro256, SameSeedSameStream) {
  Xoshiro256 a(5), b(5), c(6);
  for (int i = 0; i < 100; ++i) {
    const auto x = a.Next();
    EXPECT_EQ(x, b.Next());
    EXPECT_NE(x, c.Next());
  }
}

TEST(Xoshiro256, UniformStaysInTheUnitInterval) {
  Xoshiro256 rng(11);
  const int n = 100000;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / n, 0.5, 0.005);
}

}  // namespace
}  // namespace tentacle::random
