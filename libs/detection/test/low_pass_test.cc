// Unit tests of the detector's Butterworth low-pass: the design is libs/dsp's 2nd-order one, unity
// DC gain, -3 dB exactly at the cutoff (the point of prewarping), the 2nd-order roll-off, priming,
// and the ramp lag that sets part of the detection delay.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tentacle/detection/low_pass.h"
#include "tentacle/dsp/filter_design.h"

namespace tentacle::detection {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Steady-state amplitude ratio for a sinusoid at `f_hz`, measured after the transient.
double MeasuredGain(double f_hz, double cutoff_hz, double rate_hz) {
  ButterworthLowPass filter(cutoff_hz, rate_hz);
  const int n = static_cast<int>(rate_hz * 20.0);
  double peak = 0.0;
  for (int i = 0; i < n; ++i) {
    const double y = filter.Step(std::sin(2.0 * kPi * f_hz * i / rate_hz));
    if (i > n / 2) peak = std::max(peak, std::fabs(y));
  }
  return peak;
}

TEST(ButterworthLowPass, IsTheDspSecondOrderDesign) {
  const dsp::SosCascade design = dsp::DesignButterworthLowPass(2, 15.0, 500.0);
  ASSERT_EQ(design.size(), 1u);
  const dsp::BiquadCoefficients& expected = design.section(0).coefficients();
  const dsp::BiquadCoefficients& c = ButterworthLowPass(15.0, 500.0).coefficients();
  EXPECT_EQ(c.b0, expected.b0);
  EXPECT_EQ(c.b1, expected.b1);
  EXPECT_EQ(c.b2, expected.b2);
  EXPECT_EQ(c.a1, expected.a1);
  EXPECT_EQ(c.a2, expected.a2);
}

TEST(ButterworthLowPass, UnityGainAtDc) {
  ButterworthLowPass filter(15.0, 500.0);
  const dsp::BiquadCoefficients& c = filter.coefficients();
  EXPECT_NEAR((c.b0 + c.b1 + c.b2) / (1.0 + c.a1 + c.a2), 1.0, 1e-12);
  double y = 0.0;
  for (int i = 0; i < 2000; ++i) y = filter.Step(42.0);
  EXPECT_NEAR(y, 42.0, 1e-9);
}

TEST(ButterworthLowPass, MinusThreeDecibelsAtTheCutoffForAnyRate) {
  for (const double rate_hz : {100.0, 500.0, 1000.0}) {
    for (const double cutoff_hz : {5.0, 15.0, 40.0}) {
      EXPECT_NEAR(MeasuredGain(cutoff_hz, cutoff_hz, rate_hz), 1.0 / std::sqrt(2.0), 0.005)
          << cutoff_hz << " Hz at " << rate_hz << " Hz";
    }
  }
  // Near Nyquist the bilinear transform only holds the cutoff because of the prewarping.
  EXPECT_NEAR(MeasuredGain(40.0, 40.0, 100.0), 1.0 / std::sqrt(2.0), 0.005);
}

TEST(ButterworthLowPass, RollsOffAtFortyDecibelsPerDecade) {
  // Analogue Butterworth: |H(10 fc)| = 1/sqrt(1 + 10^4) = 0.0100; the bilinear map only steepens.
  const double gain = MeasuredGain(150.0, 15.0, 1000.0);
  EXPECT_LT(gain, 0.0101);
  EXPECT_GT(gain, 0.005);
  EXPECT_NEAR(MeasuredGain(1.0, 15.0, 500.0), 1.0, 0.001);  // passband flat
}

TEST(ButterworthLowPass, PrimeStartsInSteadyState) {
  ButterworthLowPass filter(15.0, 500.0);
  filter.Prime(60.0);
  for (int i = 0; i < 100; ++i) EXPECT_NEAR(filter.Step(60.0), 60.0, 1e-9) << i;
  // Priming again replaces whatever state the filter had built up.
  for (int i = 0; i < 100; ++i) filter.Step(i % 2 == 0 ? 500.0 : -300.0);
  filter.Prime(-25.0);
  for (int i = 0; i < 100; ++i) EXPECT_NEAR(filter.Step(-25.0), -25.0, 1e-9) << i;
}

TEST(ButterworthLowPass, PrimedFilterIsTheSteadyStateOfTheUnprimedOne) {
  // From the primed state a step must look exactly as it does after a long constant input.
  ButterworthLowPass settled(15.0, 500.0);
  for (int i = 0; i < 5000; ++i) settled.Step(80.0);
  ButterworthLowPass primed(15.0, 500.0);
  primed.Prime(80.0);
  for (int i = 0; i < 200; ++i) {
    const double x = i < 50 ? 80.0 : 180.0;
    EXPECT_NEAR(primed.Step(x), settled.Step(x), 1e-9) << i;
  }
}

TEST(ButterworthLowPass, RampLagIsTheGroupDelayAtDc) {
  // A ramp comes out delayed by sqrt(2) / (2 pi fc): 15.0 ms at 15 Hz. This is the filter's
  // share of the detection delay.
  const double rate_hz = 500.0;
  const double cutoff_hz = 15.0;
  ButterworthLowPass filter(cutoff_hz, rate_hz);
  filter.Prime(0.0);
  double y = 0.0;
  double t = 0.0;
  for (int i = 0; i <= 1000; ++i) {
    t = i / rate_hz;
    y = filter.Step(1000.0 * t);  // 1 A/s
  }
  const double lag_s = (1000.0 * t - y) / 1000.0;
  EXPECT_NEAR(lag_s, std::sqrt(2.0) / (2.0 * kPi * cutoff_hz), 2e-4);
}

}  // namespace
}  // namespace tentacle::detection
