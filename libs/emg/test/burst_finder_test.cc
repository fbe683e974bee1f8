// Unit tests of the burst rule on synthetic envelopes with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "tentacle/emg/burst_finder.h"

namespace tentacle::emg {
namespace {

constexpr double kFs = 1000.0;

// Rest at 5 with a small deterministic wobble; adds trapezoids (linear rise and fall over
// ramp_s) reaching `level` between `start_s` and `end_s`.
class Envelope {
 public:
  explicit Envelope(double duration_s) : values_(static_cast<std::size_t>(duration_s * kFs)) {
    for (std::size_t n = 0; n < values_.size(); ++n) {
      values_[n] = 5.0 + 0.5 * std::sin(0.01 * static_cast<double>(n));
    }
  }
  Envelope& Add(double start_s, double end_s, double level, double ramp_s = 0.05) {
    for (std::size_t n = 0; n < values_.size(); ++n) {
      const double t = static_cast<double>(n) / kFs;
      double w = 0.0;
      if (t >= start_s && t < start_s + ramp_s) w = (t - start_s) / ramp_s;
      if (t >= start_s + ramp_s && t < end_s - ramp_s) w = 1.0;
      if (t >= end_s - ramp_s && t < end_s) w = (end_s - t) / ramp_s;
      values_[n] += w * level;
    }
    return *this;
  }
  const std::vector<double>& values() const { return values_; }

 private:
  std::vector<double> values_;
};

TEST(FindBursts, FindsBurstsAndIgnoresLowActivityAndShortSpikes) {
  Envelope envelope(30.0);
  envelope
      .Add(2.0, 3.0, 100.0)    // a burst
      .Add(10.0, 12.0, 12.0)   // low-level activity: 12 % of the peak
      .Add(15.0, 15.12, 80.0)  // a spike: above the detection level for < 100 ms
      .Add(20.0, 21.5, 60.0);  // a smaller burst
  const BurstAnalysis a = FindBursts(envelope.values(), kFs);
  EXPECT_NEAR(a.rest_level, 5.0, 0.5);
  EXPECT_NEAR(a.peak_level, 105.0, 0.6);
  ASSERT_EQ(a.bursts.size(), 2u);
  // Onset: where the rising ramp crosses the edge level, rest + 5 % of 100 above the wobble.
  EXPECT_NEAR(a.bursts[0].onset_s, 2.0 + 0.05 * 0.05, 0.003);
  EXPECT_NEAR(a.bursts[0].offset_s, 3.0 - 0.05 * 0.05, 0.003);
  EXPECT_NEAR(a.bursts[0].peak, 105.0, 0.6);
  EXPECT_NEAR(a.bursts[1].onset_s, 20.0 + 0.05 * 0.05 * 100.0 / 60.0, 0.003);
  EXPECT_NEAR(a.bursts[1].peak_s, 20.75, 0.7);
}

TEST(FindBursts, MergesBurstsCloserThanTheGap) {
  Envelope envelope(10.0);
  envelope.Add(1.0, 1.5, 100.0).Add(2.0, 2.5, 100.0);  // 0.5 s apart
  envelope.Add(5.0, 5.5, 100.0).Add(7.0, 7.5, 100.0);  // 1.5 s apart
  BurstRule rule;
  const BurstAnalysis merged = FindBursts(envelope.values(), kFs, rule);
  ASSERT_EQ(merged.bursts.size(), 3u);
  EXPECT_NEAR(merged.bursts[0].onset_s, 1.0, 0.01);
  EXPECT_NEAR(merged.bursts[0].offset_s, 2.5, 0.01);
  rule.merge_gap_ms = 0.0;
  EXPECT_EQ(FindBursts(envelope.values(), kFs, rule).bursts.size(), 4u);
}

TEST(FindBursts, RejectsBadRules) {
  const std::vector<double> envelope(100, 1.0);
  BurstRule rule;
  rule.detection_fraction = 1.0;
  EXPECT_THROW(FindBursts(envelope, kFs, rule), std::invalid_argument);
  rule = {};
  rule.edge_fraction = 0.5;  // above the detection fraction
  EXPECT_THROW(FindBursts(envelope, kFs, rule), std::invalid_argument);
  EXPECT_THROW(FindBursts(envelope, 0.0), std::invalid_argument);
  EXPECT_TRUE(FindBursts({}, kFs).bursts.empty());
  EXPECT_TRUE(FindBursts(envelope, kFs).bursts.empty());  // flat: nothing above the levels
}

}  // namespace
}  // namespace tentacle::emg
