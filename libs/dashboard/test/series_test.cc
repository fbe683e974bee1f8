// Series: the min/max decimation keeps every bucket's extremes in time order, completes a bucket
// when time passes it, survives clock steps and non-finite input, and bounds what waits.
#include "tentacle/dashboard/series.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace tentacle::dashboard {
namespace {

struct Drained {
  std::vector<double> t, v;
};

Drained DrainAt(Series& s, double now_s) {
  Drained d;
  s.Drain(now_s, d.t, d.v);
  return d;
}

TEST(Series, KeepsEachBucketsLowestAndHighestInTimeOrder) {
  Series s(0.010);
  // 1 kHz: bucket [0, 10 ms) peaks at 3 ms and dips at 7 ms; [10, 20 ms) dips first.
  for (int i = 0; i < 20; ++i) {
    double v = 0.0;
    if (i == 3) v = 5.0;
    if (i == 7) v = -4.0;
    if (i == 12) v = -2.0;
    if (i == 18) v = 9.0;
    s.Add(i * 0.001 + 0.0001, v);
  }
  const Drained d = DrainAt(s, 0.0201);
  ASSERT_EQ(d.t.size(), 4u);
  EXPECT_DOUBLE_EQ(d.v[0], 5.0);
  EXPECT_DOUBLE_EQ(d.v[1], -4.0);
  EXPECT_DOUBLE_EQ(d.v[2], -2.0);
  EXPECT_DOUBLE_EQ(d.v[3], 9.0);
  EXPECT_NEAR(d.t[0], 0.0031, 1e-12);
  EXPECT_NEAR(d.t[3], 0.0181, 1e-12);
  EXPECT_EQ(s.added(), 20u);
}

TEST(Series, TheOpenBucketWaitsUntilTimePassesItsEnd) {
  Series s(0.010);
  s.Add(0.001, 1.0);
  s.Add(0.002, 2.0);
  EXPECT_TRUE(DrainAt(s, 0.005).t.empty());  // still open
  const Drained d = DrainAt(s, 0.0105);      // a signal that stopped still shows
  ASSERT_EQ(d.v.size(), 2u);
  EXPECT_DOUBLE_EQ(d.v[0], 1.0);
  EXPECT_DOUBLE_EQ(d.v[1], 2.0);
  EXPECT_TRUE(DrainAt(s, 1.0).t.empty());  // drained once
}

TEST(Series, OneSampleInABucketIsOnePoint) {
  Series s(0.010);
  s.Add(0.001, 7.0);
  s.Add(0.015, 8.0);  // closes the first bucket
  const Drained d = DrainAt(s, 0.03);
  ASSERT_EQ(d.v.size(), 2u);
  EXPECT_DOUBLE_EQ(d.v[0], 7.0);
  EXPECT_DOUBLE_EQ(d.v[1], 8.0);
}

TEST(Series, RateIndependentPointCount) {
  Series s(0.010);
  std::size_t points = 0;
  for (int i = 0; i < 10000; ++i) {  // 10 s at 1 kHz of a sine
    s.Add(i * 0.001, std::sin(i * 0.05));
    if (i % 40 == 0) points += DrainAt(s, i * 0.001).t.size();
  }
  points += DrainAt(s, 11.0).t.size();
  EXPECT_LE(points, 2000u);  // at most 2 per 10 ms bucket
  EXPECT_GE(points, 1000u);
}

TEST(Series, SkipsNonFiniteAndStartsAgainAfterAClockStepBack) {
  Series s(0.010);
  s.Add(1.001, 1.0);
  s.Add(std::numeric_limits<double>::quiet_NaN(), 2.0);
  s.Add(1.002, std::numeric_limits<double>::infinity());
  EXPECT_EQ(s.skipped(), 2u);
  s.Add(0.5, 3.0);  // a seek back: the old bucket closes, a new one opens
  const Drained d = DrainAt(s, 2.0);
  ASSERT_EQ(d.v.size(), 2u);
  EXPECT_DOUBLE_EQ(d.v[0], 1.0);
  EXPECT_DOUBLE_EQ(d.v[1], 3.0);
}

TEST(Series, BoundsWhatWaitsForADrain) {
  Series s(0.001, 100);
  for (int i = 0; i < 1000; ++i) s.Add(i * 0.001, i);
  const Drained d = DrainAt(s, 10.0);
  EXPECT_LE(d.t.size(), 100u);
  EXPECT_GT(s.overflowed(), 0u);
  ASSERT_FALSE(d.v.empty());
  EXPECT_DOUBLE_EQ(d.v.back(), 999.0);  // the newest kept
}

TEST(Series, RefusesABucketThatIsNotATime) {
  EXPECT_THROW(Series(0.0), std::invalid_argument);
  EXPECT_THROW(Series(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

}  // namespace
}  // namespace tentacle::dashboard
