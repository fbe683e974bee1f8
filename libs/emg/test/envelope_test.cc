// Measures the envelope candidates the default was chosen from (docs/emg.md): for each, the
// step-response delay through the whole chain and the ripple on a stationary noise carrier;
// checks the claims the choice rests on and the figures the documentation quotes.
//
// Delay: a 100 Hz sinusoid of amplitude 100 switched on at t0 (on the ADC offset); the time
// from t0 until the envelope first reaches 10 %, 50 % and 90 % of its final level (the mean
// over t0 + 3..5 s), and the overshoot above it.
// Ripple: seeded white Gaussian noise (sigma 100 counts) for 65 s; over the last 60 s, the
// coefficient of variation (std / mean) of the envelope and its 1..99 percentile spread.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "tentacle/emg/emg_chain.h"

namespace tentacle::emg {
namespace {

struct EnvelopeFigures {
  std::string name;
  double delay10_ms = 0.0;
  double delay50_ms = 0.0;
  double delay90_ms = 0.0;
  double overshoot_percent = 0.0;
  double ripple_cv_percent = 0.0;
  double spread_1_99_percent = 0.0;
};

EnvelopeFigures Measure(const std::string& name, const EmgChainConfig& config) {
  EnvelopeFigures figures;
  figures.name = name;
  const double fs = config.sample_rate_hz;
  {
    EmgChain chain(config);
    const auto t0 = static_cast<std::size_t>(2.0 * fs);
    const auto end = static_cast<std::size_t>(7.0 * fs);
    std::vector<double> envelope;
    for (std::size_t n = 0; n < end; ++n) {
      const double x =
          n < t0 ? 0.0 : 100.0 * std::sin(2.0 * M_PI * 100.0 * static_cast<double>(n - t0) / fs);
      envelope.push_back(chain.Process(2048.0 + x).envelope);
    }
    double final_level = 0.0;
    const auto from = static_cast<std::size_t>(5.0 * fs);
    for (std::size_t n = from; n < end; ++n) final_level += envelope[n];
    final_level /= static_cast<double>(end - from);
    auto delay_ms = [&](double fraction) {
      for (std::size_t n = t0; n < end; ++n) {
        if (envelope[n] >= fraction * final_level) {
          return 1e3 * static_cast<double>(n - t0) / fs;
        }
      }
      return -1.0;
    };
    figures.delay10_ms = delay_ms(0.1);
    figures.delay50_ms = delay_ms(0.5);
    figures.delay90_ms = delay_ms(0.9);
    const double peak =
        *std::max_element(envelope.begin() + static_cast<std::ptrdiff_t>(t0), envelope.end());
    figures.overshoot_percent = 100.0 * (peak / final_level - 1.0);
  }
  {
    EmgChain chain(config);
    std::mt19937 rng(1);
    std::normal_distribution<double> noise(0.0, 100.0);
    std::vector<double> envelope;
    const auto settle = static_cast<std::size_t>(5.0 * fs);
    const auto end = static_cast<std::size_t>(65.0 * fs);
    for (std::size_t n = 0; n < end; ++n) {
      const double e = chain.Process(2048.0 + noise(rng)).envelope;
      if (n >= settle) envelope.push_back(e);
    }
    double mean = 0.0;
    for (double e : envelope) mean += e;
    mean /= static_cast<double>(envelope.size());
    double variance = 0.0;
    for (double e : envelope) variance += (e - mean) * (e - mean);
    variance /= static_cast<double>(envelope.size());
    figures.ripple_cv_percent = 100.0 * std::sqrt(variance) / mean;
    std::sort(envelope.begin(), envelope.end());
    const double p1 = envelope[envelope.size() / 100];
    const double p99 = envelope[envelope.size() * 99 / 100];
    figures.spread_1_99_percent = 100.0 * (p99 - p1) / mean;
  }
  return figures;
}

EmgChainConfig LowPass(double cutoff_hz, int order) {
  EmgChainConfig config;
  config.envelope = EnvelopeKind::kLowPass;
  config.envelope_lowpass_hz = cutoff_hz;
  config.envelope_lowpass_order = order;
  return config;
}

EmgChainConfig Rms(double window_ms) {
  EmgChainConfig config;
  config.envelope = EnvelopeKind::kMovingRms;
  config.envelope_rms_window_ms = window_ms;
  return config;
}

// Delays to 50 % and 90 % of the RMS family at `ripple_percent`, interpolated linearly between
// the two windows whose ripple brackets it (`rms` sorted by window, so ripple decreasing).
std::optional<std::pair<double, double>> RmsDelaysAtRipple(const std::vector<EnvelopeFigures>& rms,
                                                           double ripple_percent) {
  for (std::size_t i = 0; i + 1 < rms.size(); ++i) {
    const auto& a = rms[i];
    const auto& b = rms[i + 1];
    if (ripple_percent <= a.ripple_cv_percent && ripple_percent >= b.ripple_cv_percent) {
      const double w =
          (a.ripple_cv_percent - ripple_percent) / (a.ripple_cv_percent - b.ripple_cv_percent);
      return std::make_pair(a.delay50_ms + w * (b.delay50_ms - a.delay50_ms),
                            a.delay90_ms + w * (b.delay90_ms - a.delay90_ms));
    }
  }
  return std::nullopt;
}

void Print(const std::vector<EnvelopeFigures>& rows) {
  std::printf(
      "| envelope | delay to 10 %% (ms) | to 50 %% (ms) | to 90 %% (ms) | overshoot (%%) | "
      "ripple std/mean (%%) | 1-99 %% spread / mean (%%) |\n|---|---:|---:|---:|---:|---:|---:|\n");
  for (const auto& r : rows) {
    std::printf("| %s | %.0f | %.0f | %.0f | %.1f | %.2f | %.1f |\n", r.name.c_str(), r.delay10_ms,
                r.delay50_ms, r.delay90_ms, r.overshoot_percent, r.ripple_cv_percent,
                r.spread_1_99_percent);
  }
}

TEST(Envelope, AtEqualRippleTheMovingRmsIsFasterThanEveryLowPass) {
  std::vector<EnvelopeFigures> low_pass;
  for (double cutoff_hz : {3.0, 5.0, 8.0}) {
    low_pass.push_back(
        Measure("low-pass, order 2, " + std::to_string(static_cast<int>(cutoff_hz)) + " Hz",
                LowPass(cutoff_hz, 2)));
  }
  low_pass.push_back(Measure("low-pass, order 1, 3 Hz", LowPass(3.0, 1)));
  low_pass.push_back(Measure("low-pass, order 4, 5 Hz", LowPass(5.0, 4)));
  std::vector<EnvelopeFigures> rms;
  for (double window_ms : {50.0, 75.0, 100.0, 150.0, 200.0}) {
    rms.push_back(Measure("moving RMS, " + std::to_string(static_cast<int>(window_ms)) + " ms",
                          Rms(window_ms)));
  }
  std::vector<EnvelopeFigures> all = low_pass;
  all.insert(all.end(), rms.begin(), rms.end());
  Print(all);
  // The claim the default rests on: at the ripple of any low-pass candidate, the RMS family
  // (interpolated between its windows) reaches 50 % and 90 % sooner.
  for (const auto& lp : low_pass) {
    const auto rms_delays = RmsDelaysAtRipple(rms, lp.ripple_cv_percent);
    ASSERT_TRUE(rms_delays.has_value()) << lp.name << ": ripple outside the RMS range";
    std::printf(
        "%s: ripple %.2f %%; delays to 50/90 %% %.0f/%.0f ms, RMS at that ripple "
        "%.0f/%.0f ms\n",
        lp.name.c_str(), lp.ripple_cv_percent, lp.delay50_ms, lp.delay90_ms, rms_delays->first,
        rms_delays->second);
    EXPECT_LT(rms_delays->first, lp.delay50_ms) << lp.name;
    EXPECT_LT(rms_delays->second, lp.delay90_ms) << lp.name;
  }
}

TEST(Envelope, DefaultDelayAndRippleAreTheDocumentedOnes) {
  const EmgChainConfig config;
  ASSERT_EQ(config.envelope, EnvelopeKind::kMovingRms);
  ASSERT_EQ(config.envelope_rms_window_ms, 100.0);
  const EnvelopeFigures f = Measure("default", config);
  Print({f});
  // A moving RMS reaches half the final amplitude when a quarter of its window holds the new
  // signal (sqrt(1/4) = 1/2): 25 ms for 100 ms, plus the band-pass's few milliseconds.
  EXPECT_GE(f.delay50_ms, 25.0);
  EXPECT_LE(f.delay50_ms, 30.0);
  // 90 %: 81 % of the window.
  EXPECT_GE(f.delay90_ms, 79.0);
  EXPECT_LE(f.delay90_ms, 86.0);
  EXPECT_LT(f.overshoot_percent, 2.0);
  EXPECT_GT(f.ripple_cv_percent, 7.0);
  EXPECT_LT(f.ripple_cv_percent, 8.5);
}

}  // namespace
}  // namespace tentacle::emg
