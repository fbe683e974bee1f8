// Unit tests of the EMG chain: configuration checks, the measured response of the chain against
// its designed response (notch depth, 1 Hz rejection, pass-band flatness, other rates and 50 Hz
// with harmonics), the handling of NaN, infinite and overflowing samples, the start at an ADC
// offset, subnormal flushing, and the multi-channel wrapper.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "tentacle/dsp/sine_fit.h"
#include "tentacle/dsp/sos_cascade.h"
#include "tentacle/emg/emg_chain.h"

namespace tentacle::emg {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kAdcOffset = 2048.0;  // a 12-bit ADC's mid-scale, as in the paper's rig

// Measured gain (dB) from raw input to `filtered` for a sinusoid of amplitude 100 at f, riding
// on the ADC offset: settle for settle_s, then fit over measure_s.
double MeasuredGainDb(const EmgChainConfig& config, double f, double settle_s = 5.0,
                      double measure_s = 5.0) {
  EmgChain chain(config);
  const double fs = config.sample_rate_hz;
  const auto settle = static_cast<std::size_t>(settle_s * fs);
  const auto total = settle + static_cast<std::size_t>(measure_s * fs);
  constexpr double kAmplitude = 100.0;
  std::vector<double> out;
  for (std::size_t n = 0; n < total; ++n) {
    const double x =
        kAdcOffset + kAmplitude * std::sin(2.0 * M_PI * f * static_cast<double>(n) / fs);
    const EmgSample s = chain.Process(x);
    if (n >= settle) out.push_back(s.filtered);
  }
  const dsp::SineFit fit = dsp::FitSine(out.data(), out.size(), f, fs, settle);
  return 20.0 * std::log10(fit.amplitude / kAmplitude);
}

std::string ErrorOf(const EmgChainConfig& config) {
  try {
    config.Validate();
  } catch (const std::invalid_argument& e) {
    // The constructor must reject it the same way.
    EXPECT_THROW(EmgChain{config}, std::invalid_argument);
    return e.what();
  }
  return "(accepted)";
}

TEST(EmgChainConfig, DefaultsAreValid) {
  EmgChainConfig config;
  EXPECT_NO_THROW(config.Validate());
  EXPECT_EQ(config.envelope, EnvelopeKind::kMovingRms);
  EXPECT_EQ(config.RmsWindowSamples(), 100);
  EXPECT_EQ(config.InvalidResetSamples(), 50);
  EXPECT_EQ(ParseEnvelopeKind("rms"), EnvelopeKind::kMovingRms);
  EXPECT_EQ(ParseEnvelopeKind("lowpass"), EnvelopeKind::kLowPass);
  EXPECT_FALSE(ParseEnvelopeKind("mav").has_value());
}

TEST(EmgChainConfig, RejectsImpossibleDesignsNamingTheField) {
  struct Case {
    const char* field;
    std::function<void(EmgChainConfig&)> mutate;
  };
  const std::vector<Case> cases = {
      {"sample_rate_hz", [](EmgChainConfig& c) { c.sample_rate_hz = 0.0; }},
      {"sample_rate_hz", [](EmgChainConfig& c) { c.sample_rate_hz = -1000.0; }},
      {"sample_rate_hz", [](EmgChainConfig& c) { c.sample_rate_hz = kNaN; }},
      {"sample_rate_hz", [](EmgChainConfig& c) { c.sample_rate_hz = kInf; }},
      {"centring_time_constant_s", [](EmgChainConfig& c) { c.centring_time_constant_s = 0.0; }},
      {"highpass_hz", [](EmgChainConfig& c) { c.highpass_hz = 0.0; }},
      {"highpass_hz", [](EmgChainConfig& c) { c.highpass_hz = 500.0; }},
      {"highpass_hz", [](EmgChainConfig& c) { c.highpass_hz = kNaN; }},
      {"highpass_order", [](EmgChainConfig& c) { c.highpass_order = 0; }},
      {"highpass_order", [](EmgChainConfig& c) { c.highpass_order = 9; }},
      {"lowpass_hz", [](EmgChainConfig& c) { c.lowpass_hz = 500.0; }},
      {"lowpass_hz", [](EmgChainConfig& c) { c.lowpass_hz = 600.0; }},
      {"lowpass_hz", [](EmgChainConfig& c) { c.lowpass_hz = kNaN; }},
      {"lowpass_hz", [](EmgChainConfig& c) { c.lowpass_hz = 15.0; }},       // below the high-pass
      {"lowpass_hz", [](EmgChainConfig& c) { c.sample_rate_hz = 500.0; }},  // 450 >= 250
      {"lowpass_order", [](EmgChainConfig& c) { c.lowpass_order = 0; }},
      {"lowpass_order", [](EmgChainConfig& c) { c.lowpass_order = 12; }},
      {"notch_hz", [](EmgChainConfig& c) { c.notch_hz = 0.0; }},
      {"notch_hz", [](EmgChainConfig& c) { c.notch_hz = -60.0; }},
      {"notch_hz", [](EmgChainConfig& c) { c.notch_hz = 500.0; }},
      {"notch_hz", [](EmgChainConfig& c) { c.notch_hz = kNaN; }},
      {"notch_q", [](EmgChainConfig& c) { c.notch_q = 0.0; }},
      {"notch_q", [](EmgChainConfig& c) { c.notch_q = kNaN; }},
      {"notch_q", [](EmgChainConfig& c) { c.notch_q = 0.1; }},  // 600 Hz wide
      {"notch_harmonics", [](EmgChainConfig& c) { c.notch_harmonics = 0; }},
      {"notch_harmonics", [](EmgChainConfig& c) { c.notch_harmonics = 9; }},
      {"notch_harmonics",
       [](EmgChainConfig& c) {
         c.notch_harmonics = 8;
         c.notch_hz = 70.0;
       }},  // 560 Hz
      {"envelope_lowpass_hz", [](EmgChainConfig& c) { c.envelope_lowpass_hz = 0.0; }},
      {"envelope_lowpass_hz", [](EmgChainConfig& c) { c.envelope_lowpass_hz = 800.0; }},
      {"envelope_lowpass_order", [](EmgChainConfig& c) { c.envelope_lowpass_order = 0; }},
      {"envelope_rms_window_ms", [](EmgChainConfig& c) { c.envelope_rms_window_ms = 0.0; }},
      {"envelope_rms_window_ms", [](EmgChainConfig& c) { c.envelope_rms_window_ms = kNaN; }},
      {"envelope_rms_window_ms", [](EmgChainConfig& c) { c.envelope_rms_window_ms = 0.2; }},
      {"envelope_rms_window_ms", [](EmgChainConfig& c) { c.envelope_rms_window_ms = 1e6; }},
      {"invalid_reset_ms", [](EmgChainConfig& c) { c.invalid_reset_ms = -1.0; }},
      {"invalid_reset_ms", [](EmgChainConfig& c) { c.invalid_reset_ms = kNaN; }},
  };
  for (const Case& test_case : cases) {
    EmgChainConfig config;
    test_case.mutate(config);
    const std::string error = ErrorOf(config);
    EXPECT_NE(error.find(test_case.field), std::string::npos)
        << "expected '" << test_case.field << "' in: " << error;
  }
  // A disabled notch is not checked.
  EmgChainConfig no_notch;
  no_notch.notch_enabled = false;
  no_notch.notch_hz = -1.0;
  EXPECT_NO_THROW(no_notch.Validate());
  // Any rate works once the cut-offs fit under its Nyquist frequency.
  EmgChainConfig slow;
  slow.sample_rate_hz = 500.0;
  slow.lowpass_hz = 200.0;
  EXPECT_NO_THROW(slow.Validate());
}

// The designed response of the default chain at 1 kHz against the gain measured with sinusoids;
// prints the table docs/emg.md quotes.
TEST(EmgChain, MeasuredResponseMatchesDesign) {
  const EmgChainConfig config;
  const EmgChain chain(config);
  std::printf("| frequency (Hz) | designed (dB) | measured (dB) |\n|---:|---:|---:|\n");
  double flat_min_db = 1e9;
  double flat_max_db = -1e9;
  for (double f :
       {1.0,  5.0,  10.0, 15.0,  20.0,  30.0,  40.0,  50.0,  55.0,  58.0,  59.0,  60.0,  61.0, 62.0,
        65.0, 70.0, 80.0, 100.0, 150.0, 200.0, 300.0, 350.0, 400.0, 420.0, 450.0, 475.0, 490.0}) {
    const double designed_db = dsp::GainDb(chain.FilterResponse(f));
    const double measured_db = MeasuredGainDb(config, f);
    std::printf("| %g | %.3f | %.3f |\n", f, designed_db, measured_db);
    if (designed_db > -60.0) {
      EXPECT_NEAR(measured_db, designed_db, 0.01) << f << " Hz";
    }
    // Pass band: 40..400 Hz, away from the notch by more than 10 Hz.
    if (f >= 40.0 && f <= 400.0 && std::fabs(f - config.notch_hz) > 10.0) {
      flat_min_db = std::min(flat_min_db, measured_db);
      flat_max_db = std::max(flat_max_db, measured_db);
    }
  }
  std::printf("pass band 40-400 Hz (notch +-10 Hz excluded): %.4f .. %.4f dB\n", flat_min_db,
              flat_max_db);
  EXPECT_GT(flat_min_db, -0.1);
  EXPECT_LT(flat_max_db, 0.01);
  EXPECT_LT(MeasuredGainDb(config, 60.0), -40.0);
  EXPECT_LT(MeasuredGainDb(config, 1.0), -30.0);
}

TEST(EmgChain, FiftyHertzWithHarmonicsAtFourKilohertz) {
  EmgChainConfig config;
  config.sample_rate_hz = 4000.0;
  config.notch_hz = 50.0;
  config.notch_harmonics = 3;
  const EmgChain chain(config);
  EXPECT_EQ(chain.filter().size(), 2u + 2u + 3u);
  for (double f : {50.0, 100.0, 150.0}) {
    EXPECT_LT(MeasuredGainDb(config, f, 3.0, 2.0), -40.0) << f << " Hz";
  }
  EXPECT_LT(MeasuredGainDb(config, 1.0, 3.0, 3.0), -30.0);
  for (double f : {10.0, 30.0, 75.0, 125.0, 200.0, 440.0, 800.0, 1500.0}) {
    EXPECT_NEAR(MeasuredGainDb(config, f, 3.0, 2.0), dsp::GainDb(chain.FilterResponse(f)), 0.01)
        << f << " Hz";
  }
  // 60 Hz is no longer notched.
  EXPECT_GT(dsp::GainDb(chain.FilterResponse(60.0)), -1.0);
}

TEST(EmgChain, StartingAtAnAdcOffsetGivesTheSameOutputAsStartingAtZero) {
  // The centring starts at the first sample, so a stream at 2048 counts does not kick the
  // high-pass; with the mean started at 0 the first output would be a 2048-count step.
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 20.0);
  EmgChain at_offset;
  EmgChain at_zero;
  for (int n = 0; n < 3000; ++n) {
    const double x = noise(rng);
    const EmgSample a = at_offset.Process(kAdcOffset + x);
    const EmgSample b = at_zero.Process(x);
    ASSERT_NEAR(a.filtered, b.filtered, 1e-9) << n;
    ASSERT_NEAR(a.envelope, b.envelope, 1e-9) << n;
  }
}

std::vector<double> Noise(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 50.0);
  std::vector<double> x(n);
  for (auto& v : x) v = kAdcOffset + noise(rng);
  return x;
}

TEST(EmgChain, ANonFiniteSampleIsSkippedWithTheStateHeld) {
  for (EnvelopeKind kind : {EnvelopeKind::kMovingRms, EnvelopeKind::kLowPass}) {
    for (double bad : {kNaN, kInf, -kInf}) {
      EmgChainConfig config;
      config.envelope = kind;
      EmgChain with_bad(config);
      EmgChain without(config);
      const std::vector<double> x = Noise(2000, 9);
      double last_envelope = 0.0;
      for (std::size_t n = 0; n < x.size(); ++n) {
        if (n == 1000) {
          // Three bad samples in a row, well under the 50-sample reset limit.
          for (int k = 0; k < 3; ++k) {
            const EmgSample s = with_bad.Process(bad);
            EXPECT_FALSE(s.valid);
            EXPECT_EQ(s.filtered, 0.0);
            EXPECT_EQ(s.rectified, 0.0);
            EXPECT_EQ(s.envelope, last_envelope);  // held
          }
        }
        const EmgSample a = with_bad.Process(x[n]);
        const EmgSample b = without.Process(x[n]);
        ASSERT_TRUE(a.valid);
        // The bad samples left no trace: the two chains agree exactly.
        ASSERT_EQ(a.envelope, b.envelope) << "sample " << n;
        ASSERT_EQ(a.filtered, b.filtered) << "sample " << n;
        last_envelope = a.envelope;
      }
      EXPECT_EQ(with_bad.invalid_samples(), 3u);
      EXPECT_EQ(with_bad.resets(), 0u);
    }
  }
}

TEST(EmgChain, ALongInvalidRunResetsTheChain) {
  const std::vector<double> x = Noise(3000, 13);
  const EmgChainConfig config;  // reset after more than 50 invalid samples at 1 kHz
  for (int run : {50, 51, 500}) {
    EmgChain chain(config);
    for (std::size_t n = 0; n < 1000; ++n) chain.Process(x[n]);
    EmgSample s;
    for (int k = 0; k < run; ++k) s = chain.Process(kNaN);
    EXPECT_FALSE(s.valid);
    const bool reset = run > 50;
    EXPECT_EQ(chain.resets(), reset ? 1u : 0u) << run;
    if (reset) {
      EXPECT_EQ(s.envelope, 0.0);  // nothing held after a reset
    }
    // After a reset the chain behaves exactly like a new one; otherwise like one that never
    // saw the run.
    EmgChain reference(config);
    if (!reset) {
      for (std::size_t n = 0; n < 1000; ++n) reference.Process(x[n]);
    }
    for (std::size_t n = 1000; n < x.size(); ++n) {
      const EmgSample a = chain.Process(x[n]);
      const EmgSample b = reference.Process(x[n]);
      ASSERT_EQ(a.envelope, b.envelope) << "run " << run << " sample " << n;
    }
  }
}

TEST(EmgChain, ZeroResetTimeResetsOnTheFirstInvalidSample) {
  EmgChainConfig config;
  config.invalid_reset_ms = 0.0;
  EmgChain chain(config);
  for (double x : Noise(500, 2)) chain.Process(x);
  EXPECT_EQ(chain.Process(kNaN).envelope, 0.0);
  EXPECT_EQ(chain.resets(), 1u);
  chain.Process(kNaN);
  EXPECT_EQ(chain.resets(), 1u);  // one reset per run, not per sample
}

TEST(EmgChain, AnOverflowingStateResetsInsteadOfPoisoning) {
  const std::vector<double> x = Noise(3000, 21);
  EmgChain chain;
  for (std::size_t n = 0; n < 1000; ++n) chain.Process(x[n]);
  // Finite, but the high-pass's b1 * x overflows to infinity. The stream from here on is
  // DBL_MAX, x[1000], x[1001], ...; the reset must come within a few samples.
  std::vector<double> stream = {DBL_MAX};
  stream.insert(stream.end(), x.begin() + 1000, x.end());
  std::size_t reset_at = 0;  // index in `stream` of the sample reported invalid, plus one
  for (std::size_t k = 0; k < 10; ++k) {
    if (!chain.Process(stream[k]).valid) {
      reset_at = k + 1;
      break;
    }
  }
  ASSERT_NE(reset_at, 0u) << "the overflow was not detected";
  EXPECT_EQ(chain.resets(), 1u);
  EmgChain fresh;
  for (std::size_t k = reset_at; k < stream.size(); ++k) {
    const EmgSample a = chain.Process(stream[k]);
    const EmgSample b = fresh.Process(stream[k]);
    ASSERT_TRUE(a.valid);
    ASSERT_TRUE(std::isfinite(a.envelope));
    ASSERT_EQ(a.envelope, b.envelope) << k;
  }
}

TEST(EmgChain, NoSubnormalStateAfterTheSignalDiesAway) {
  // One impulse, then zeros for 30 minutes of samples: without the periodic flush the centring
  // mean and every filter state would sink through the subnormal range.
  for (EnvelopeKind kind : {EnvelopeKind::kMovingRms, EnvelopeKind::kLowPass}) {
    EmgChainConfig config;
    config.envelope = kind;
    EmgChain chain(config);
    chain.Process(0.0);
    chain.Process(1000.0);
    std::size_t subnormal = 0;
    auto check = [&subnormal](double v) {
      if (std::fpclassify(v) == FP_SUBNORMAL) ++subnormal;
    };
    for (int n = 0; n < 1'800'000; ++n) {
      const EmgSample s = chain.Process(0.0);
      if (n % 997 == 0) {
        check(s.filtered);
        check(s.envelope);
        check(chain.centre());
        for (const dsp::SosCascade* cascade : {&chain.filter(), &chain.envelope_filter()}) {
          for (std::size_t i = 0; i < cascade->size(); ++i) {
            check(cascade->section(i).state1());
            check(cascade->section(i).state2());
          }
        }
      }
    }
    EXPECT_EQ(subnormal, 0u) << ToString(kind);
    EXPECT_EQ(chain.centre(), 0.0);  // flushed, not merely tiny
  }
}

TEST(MultiChannelEmgChain, EveryChannelMatchesASingleChain) {
  constexpr std::size_t kChannels = 3;
  constexpr std::size_t kFrames = 3000;
  MultiChannelEmgChain multi(kChannels);
  std::vector<EmgChain> singles(kChannels);
  std::vector<std::vector<double>> x;
  for (std::size_t c = 0; c < kChannels; ++c)
    x.push_back(Noise(kFrames, static_cast<unsigned>(100 + c)));
  std::vector<double> interleaved(kFrames * kChannels);
  for (std::size_t f = 0; f < kFrames; ++f) {
    for (std::size_t c = 0; c < kChannels; ++c) interleaved[f * kChannels + c] = x[c][f];
  }
  // A NaN on channel 1 only must not touch the others.
  interleaved[1500 * kChannels + 1] = kNaN;
  std::vector<EmgSample> out(kFrames * kChannels);
  multi.ProcessBlock(interleaved.data(), kFrames / 2, out.data());
  for (std::size_t f = kFrames / 2; f < kFrames; ++f) {
    multi.Process(&interleaved[f * kChannels], &out[f * kChannels]);
  }
  for (std::size_t c = 0; c < kChannels; ++c) {
    for (std::size_t f = 0; f < kFrames; ++f) {
      const EmgSample expected = singles[c].Process(interleaved[f * kChannels + c]);
      const EmgSample& got = out[f * kChannels + c];
      ASSERT_EQ(got.valid, expected.valid);
      ASSERT_EQ(got.envelope, expected.envelope) << "channel " << c << " frame " << f;
    }
  }
  EXPECT_EQ(multi.channel(1).invalid_samples(), 1u);
  EXPECT_EQ(multi.channel(0).invalid_samples(), 0u);
  EXPECT_THROW(MultiChannelEmgChain(0), std::invalid_argument);
  EXPECT_THROW(MultiChannelEmgChain(MultiChannelEmgChain::kMaxChannels + 1), std::invalid_argument);
  EXPECT_NO_THROW(MultiChannelEmgChain(MultiChannelEmgChain::kMaxChannels));
}

}  // namespace
}  // namespace tentacle::emg
