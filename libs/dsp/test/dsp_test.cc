// Unit tests of the filter designs, the cascade, the smoothers and the sine fit. The designs are
// checked against independent references (published coefficients, the closed-form magnitude of
// a bilinear Butterworth filter, a direct-form-I filter written here), and the cascades are
// driven with sinusoids whose measured gain must match the analytic frequency response.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "tentacle/dsp/biquad.h"
#include "tentacle/dsp/filter_design.h"
#include "tentacle/dsp/sine_fit.h"
#include "tentacle/dsp/smoothers.h"
#include "tentacle/dsp/sos_cascade.h"

namespace tentacle::dsp {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// |H|^2 of an order-n Butterworth filter after the bilinear transform prewarped at fc:
// the analog magnitude evaluated at the warped frequency tan(pi f / fs).
double BilinearButterworthGain(bool low_pass, int order, double f, double fc, double fs) {
  const double ratio = std::tan(M_PI * f / fs) / std::tan(M_PI * fc / fs);
  const double r = low_pass ? ratio : 1.0 / ratio;
  return 1.0 / std::sqrt(1.0 + std::pow(r, 2.0 * order));
}

// Measured gain of `cascade` for a unit sinusoid at f: settle, then fit over `measure_s`.
double MeasuredGain(SosCascade cascade, double f, double fs, double settle_s, double measure_s) {
  const auto settle = static_cast<std::size_t>(settle_s * fs);
  const auto measure = static_cast<std::size_t>(measure_s * fs);
  std::vector<double> out;
  out.reserve(measure);
  for (std::size_t n = 0; n < settle + measure; ++n) {
    const double y = cascade.Process(std::sin(2.0 * M_PI * f * static_cast<double>(n) / fs));
    if (n >= settle) out.push_back(y);
  }
  return FitSine(out.data(), out.size(), f, fs, settle).amplitude;
}

bool Stable(const SosCascade& cascade) {
  for (std::size_t i = 0; i < cascade.size(); ++i) {
    const auto& c = cascade.section(i).coefficients();
    // Roots of z^2 + a1 z + a2 inside the unit circle (Jury conditions).
    if (!(std::fabs(c.a2) < 1.0 && std::fabs(c.a1) < 1.0 + c.a2)) return false;
  }
  return true;
}

template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(Biquad, MatchesDirectFormOneOnRandomInput) {
  const BiquadCoefficients c{0.2, -0.3, 0.15, -1.1, 0.45};
  Biquad biquad(c);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
  for (int n = 0; n < 2000; ++n) {
    const double x = noise(rng);
    const double expected = c.b0 * x + c.b1 * x1 + c.b2 * x2 - c.a1 * y1 - c.a2 * y2;
    x2 = x1;
    x1 = x;
    y2 = y1;
    y1 = expected;
    ASSERT_NEAR(biquad.Process(x), expected, 1e-12) << "sample " << n;
  }
  biquad.Reset();
  EXPECT_DOUBLE_EQ(biquad.Process(1.0), c.b0);  // state really cleared
}

TEST(Butterworth, SecondOrderLowPassMatchesPublishedCoefficients) {
  // scipy.signal.butter(2, 100, fs=1000) (also the classic textbook example).
  SosCascade lp = DesignButterworthLowPass(2, 100.0, 1000.0);
  ASSERT_EQ(lp.size(), 1u);
  const auto& c = lp.section(0).coefficients();
  EXPECT_NEAR(c.b0, 0.0674552739, 1e-9);
  EXPECT_NEAR(c.b1, 0.1349105478, 1e-9);
  EXPECT_NEAR(c.b2, 0.0674552739, 1e-9);
  EXPECT_NEAR(c.a1, -1.1429805025, 1e-9);
  EXPECT_NEAR(c.a2, 0.4128015981, 1e-9);
}

TEST(Butterworth, ResponseMatchesClosedFormForEveryOrderAndSeveralRates) {
  for (double fs : {250.0, 1000.0, 4000.0, 10000.0}) {
    for (int order = 1; order <= kMaxButterworthOrder; ++order) {
      for (double fc_fraction : {0.01, 0.1, 0.45, 0.9}) {
        const double fc = fc_fraction * fs / 2.0;
        SosCascade lp = DesignButterworthLowPass(order, fc, fs);
        SosCascade hp = DesignButterworthHighPass(order, fc, fs);
        EXPECT_EQ(lp.size(), static_cast<std::size_t>((order + 1) / 2));
        EXPECT_TRUE(Stable(lp)) << "lp order " << order << " fc " << fc << " fs " << fs;
        EXPECT_TRUE(Stable(hp)) << "hp order " << order << " fc " << fc << " fs " << fs;
        for (double f_fraction : {0.001, 0.05, 0.2, 0.5, 0.8, 0.99}) {
          const double f = f_fraction * fs / 2.0;
          EXPECT_NEAR(std::abs(FrequencyResponse(lp, f, fs)),
                      BilinearButterworthGain(true, order, f, fc, fs), 1e-9)
              << "lp order " << order << " fc " << fc << " f " << f << " fs " << fs;
          EXPECT_NEAR(std::abs(FrequencyResponse(hp, f, fs)),
                      BilinearButterworthGain(false, order, f, fc, fs), 1e-9)
              << "hp order " << order << " fc " << fc << " f " << f << " fs " << fs;
        }
        EXPECT_NEAR(GainDb(FrequencyResponse(lp, fc, fs)), -3.0103, 1e-3);
        EXPECT_NEAR(GainDb(FrequencyResponse(hp, fc, fs)), -3.0103, 1e-3);
      }
    }
  }
}

TEST(Butterworth, DcAndNyquistGains) {
  SosCascade lp = DesignButterworthLowPass(5, 30.0, 1000.0);
  SosCascade hp = DesignButterworthHighPass(5, 30.0, 1000.0);
  EXPECT_NEAR(std::abs(FrequencyResponse(lp, 0.0, 1000.0)), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(FrequencyResponse(lp, 500.0, 1000.0)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(FrequencyResponse(hp, 0.0, 1000.0)), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(FrequencyResponse(hp, 500.0, 1000.0)), 1.0, 1e-12);
}

TEST(Butterworth, MeasuredSinusoidGainMatchesAnalyticResponse) {
  const double fs = 1000.0;
  SosCascade band = DesignButterworthHighPass(4, 20.0, fs);
  band.Append(DesignButterworthLowPass(4, 450.0, fs));
  for (double f : {2.0, 10.0, 20.0, 35.0, 100.0, 250.0, 400.0, 450.0, 480.0}) {
    const double designed_db = GainDb(FrequencyResponse(band, f, fs));
    const double measured_db = GainDb(MeasuredGain(band, f, fs, 3.0, 4.0));
    EXPECT_NEAR(measured_db, designed_db, 0.01) << f << " Hz";
  }
}

TEST(Notch, ZeroAtTheNotchAndBandwidthFromQ) {
  for (double fs : {1000.0, 4000.0}) {
    for (double f0 : {50.0, 60.0}) {
      const double q = 20.0;
      const BiquadCoefficients c = DesignNotch(f0, q, fs);
      EXPECT_LT(std::abs(FrequencyResponse(c, f0, fs)), 1e-10);
      EXPECT_NEAR(std::abs(FrequencyResponse(c, 0.0, fs)), 1.0, 1e-12);
      EXPECT_NEAR(std::abs(FrequencyResponse(c, fs / 2.0, fs)), 1.0, 1e-12);
      // The -3 dB points, searched on a 1 mHz grid, are f0 / q apart.
      double low = 0.0;
      double high = 0.0;
      for (double f = f0 - 10.0; f < f0 + 10.0; f += 0.001) {
        const double g = std::abs(FrequencyResponse(c, f, fs));
        if (f < f0 && g > std::sqrt(0.5)) low = f;
        if (f > f0 && g < std::sqrt(0.5)) high = f;
      }
      EXPECT_NEAR(high - low, f0 / q, 0.003) << f0 << " Hz at " << fs;
    }
  }
}

TEST(Notch, MeasuredAttenuationAtTheNotchIsAtLeast40Db) {
  const double fs = 1000.0;
  SosCascade notch;
  notch.Append(DesignNotch(60.0, 20.0, fs));
  const double at_notch_db = GainDb(MeasuredGain(notch, 60.0, fs, 2.0, 3.0));
  EXPECT_LT(at_notch_db, -40.0);
  // Off the notch the measured gain still follows the design.
  for (double f : {30.0, 55.0, 59.0, 61.0, 70.0, 120.0}) {
    EXPECT_NEAR(GainDb(MeasuredGain(notch, f, fs, 2.0, 3.0)),
                GainDb(FrequencyResponse(notch, f, fs)), 0.01)
        << f << " Hz";
  }
}

TEST(Design, RejectsImpossibleParametersNamingThem) {
  EXPECT_NE(ErrorOf([] { DesignButterworthLowPass(0, 10.0, 1000.0); }).find("order"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { DesignButterworthLowPass(9, 10.0, 1000.0); }).find("order"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { DesignButterworthHighPass(-2, 10.0, 1000.0); }).find("order"),
            std::string::npos);
  for (double cutoff : {0.0, -5.0, 500.0, 600.0, kNaN, kInf}) {
    EXPECT_NE(ErrorOf([&] { DesignButterworthLowPass(2, cutoff, 1000.0); }).find("cutoff_hz"),
              std::string::npos)
        << cutoff;
    EXPECT_NE(ErrorOf([&] { DesignButterworthHighPass(2, cutoff, 1000.0); }).find("cutoff_hz"),
              std::string::npos)
        << cutoff;
  }
  for (double fs : {0.0, -1000.0, kNaN, kInf}) {
    EXPECT_NE(ErrorOf([&] { DesignButterworthLowPass(2, 10.0, fs); }).find("sample_rate_hz"),
              std::string::npos)
        << fs;
    EXPECT_NE(ErrorOf([&] { DesignNotch(60.0, 20.0, fs); }).find("sample_rate_hz"),
              std::string::npos)
        << fs;
  }
  for (double f0 : {0.0, -60.0, 500.0, 700.0, kNaN}) {
    EXPECT_NE(ErrorOf([&] { DesignNotch(f0, 20.0, 1000.0); }).find("notch_hz"), std::string::npos)
        << f0;
  }
  for (double q : {0.0, -1.0, 0.1, kNaN, kInf}) {  // 0.1: a 600 Hz wide notch
    EXPECT_NE(ErrorOf([&] { DesignNotch(60.0, q, 1000.0); }).find("q ="), std::string::npos) << q;
  }
}

TEST(SosCascade, CapacityIsEnforced) {
  SosCascade cascade;
  for (std::size_t i = 0; i < SosCascade::kMaxSections; ++i) cascade.Append(BiquadCoefficients{});
  EXPECT_THROW(cascade.Append(BiquadCoefficients{}), std::length_error);
  SosCascade two = DesignButterworthLowPass(4, 10.0, 1000.0);
  SosCascade almost_full;
  for (std::size_t i = 0; i + 1 < SosCascade::kMaxSections; ++i) {
    almost_full.Append(BiquadCoefficients{});
  }
  EXPECT_THROW(almost_full.Append(two), std::length_error);
  EXPECT_EQ(almost_full.size(), SosCascade::kMaxSections - 1);  // unchanged on failure
}

TEST(SosCascade, FlushTinyStateRemovesSubnormals) {
  SosCascade hp = DesignButterworthHighPass(4, 20.0, 1000.0);
  hp.Process(1.0);
  // Zero input: the states decay geometrically; after 20 s they are far below 1e-200.
  for (int n = 0; n < 20000; ++n) hp.Process(0.0);
  hp.FlushTinyState(1e-200);
  for (std::size_t i = 0; i < hp.size(); ++i) {
    EXPECT_EQ(hp.section(i).state1(), 0.0);
    EXPECT_EQ(hp.section(i).state2(), 0.0);
  }
}

TEST(OnePoleLowPass, StepReachesOneMinusInverseEAtTheTimeConstant) {
  const double fs = 1000.0;
  OnePoleLowPass lp(0.1, fs);
  double y = 0.0;
  for (int n = 0; n < 100; ++n) y = lp.Process(1.0);
  EXPECT_NEAR(y, 1.0 - std::exp(-1.0), 1e-9);
  lp.Reset(5.0);
  EXPECT_DOUBLE_EQ(lp.value(), 5.0);
  EXPECT_THROW(OnePoleLowPass(0.0, fs), std::invalid_argument);
  EXPECT_THROW(OnePoleLowPass(kNaN, fs), std::invalid_argument);
  EXPECT_THROW(OnePoleLowPass(0.1, -1.0), std::invalid_argument);
}

TEST(MovingRms, MatchesBruteForce) {
  const std::size_t window = 37;
  MovingRms rms(window);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 3.0);
  std::vector<double> x;
  for (int n = 0; n < 1000; ++n) {
    x.push_back(noise(rng));
    double sum = 0.0;
    for (std::size_t k = 0; k < window && k < x.size(); ++k) {
      sum += x[x.size() - 1 - k] * x[x.size() - 1 - k];
    }
    ASSERT_NEAR(rms.Process(x.back()), std::sqrt(sum / window), 1e-12) << "sample " << n;
  }
}

TEST(MovingRms, NoDriftAfterLargeThenSmallSignal) {
  // A million samples of amplitude 1e4, then quiet samples of amplitude 1e-3: a plain running
  // sum would be left with a rounding residue far above 1e-6 (the quiet sum of squares).
  const std::size_t window = 100;
  MovingRms rms(window);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> loud(-1e4, 1e4);
  for (int n = 0; n < 1'000'000; ++n) rms.Process(loud(rng));
  double y = 0.0;
  for (std::size_t n = 0; n < 3 * window; ++n) y = rms.Process(1e-3);
  EXPECT_NEAR(y, 1e-3, 1e-12);
  EXPECT_THROW(MovingRms(0), std::invalid_argument);
  EXPECT_THROW(MovingRms(MovingRms::kMaxWindowSamples + 1), std::invalid_argument);
}

TEST(MovingRms, RecoversFromAnOverflowingSample) {
  MovingRms rms(10);
  rms.Process(1e200);  // its square is +inf
  double y = 0.0;
  for (int n = 0; n < 30; ++n) y = rms.Process(2.0);
  EXPECT_DOUBLE_EQ(y, 2.0);
}

TEST(FitSine, RecoversAmplitudePhaseAndOffset) {
  const double fs = 1000.0;
  const double f = 37.3;  // not an integer number of periods in the block
  std::vector<double> x;
  for (std::size_t n = 100; n < 1100; ++n) {
    x.push_back(0.5 + 2.5 * std::sin(2.0 * M_PI * f * static_cast<double>(n) / fs + 0.7));
  }
  const SineFit fit = FitSine(x.data(), x.size(), f, fs, 100);
  EXPECT_NEAR(fit.amplitude, 2.5, 1e-9);
  EXPECT_NEAR(fit.phase_rad, 0.7, 1e-9);
  EXPECT_NEAR(fit.offset, 0.5, 1e-9);
  EXPECT_LT(fit.residual_rms, 1e-9);
  EXPECT_THROW(FitSine(x.data(), 2, f, fs), std::invalid_argument);
  EXPECT_THROW(FitSine(x.data(), x.size(), 600.0, fs), std::invalid_argument);
}

}  // namespace
}  // namespace tentacle::dsp
