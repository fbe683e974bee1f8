// The synthetic sEMG without a pty: its spectrum (power between 20 and 450 Hz apart from the
// hum line, median frequency like the real recording's), RMS following the activation profile,
// fatigue, determinism by seed, clipping within the ADC range, DC, hum and artefacts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "tentacle/board/adc_recording.h"
#include "tentacle/board/emg_synth.h"
#include "tentacle/board/frame.h"

namespace tentacle::board {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Quiet settings: only the EMG component unless a test turns the rest on.
SynthSettings Quiet() {
  SynthSettings s;
  s.adc_bits = 12;
  s.dc_offset_counts = 2048;
  s.mvc_amplitude_counts = 150;
  s.rest_noise_counts = 0;
  s.hum_amplitude_counts = 0;
  s.artefact_rate_per_s = 0;
  return s;
}

ActivationPhase Phase(double duration_s, double start, double end, int channel = 0) {
  ActivationPhase p;
  p.duration_s = duration_s;
  p.start_activation = start;
  p.end_activation = end;
  p.channel = channel;
  return p;
}

// Channel `channel` of `seconds` of output, as doubles (counts).
std::vector<double> Generate(const SynthSettings& s, double seconds, int channel = 0,
                             EmgSynth* keep = nullptr) {
  EmgSynth local(s);
  EmgSynth& synth = keep != nullptr ? *keep : local;
  std::vector<std::uint16_t> counts(static_cast<std::size_t>(s.channel_count));
  std::vector<double> out;
  const auto n = static_cast<std::size_t>(seconds * s.sample_rate_hz);
  for (std::size_t i = 0; i < n; ++i) {
    synth.Next(counts.data());
    out.push_back(counts[static_cast<std::size_t>(channel)]);
  }
  return out;
}

double Rms(const std::vector<double>& x, std::size_t begin, std::size_t end, double mean) {
  double sum = 0.0;
  for (std::size_t i = begin; i < end; ++i) sum += (x[i] - mean) * (x[i] - mean);
  return std::sqrt(sum / static_cast<double>(end - begin));
}

void Fft(std::vector<std::complex<double>>& a) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::complex<double> w = std::polar(1.0, -2.0 * kPi / static_cast<double>(len));
    for (std::size_t i = 0; i < n; i += len) {
      std::complex<double> wn(1.0);
      for (std::size_t k = 0; k < len / 2; ++k) {
        const auto u = a[i + k];
        const auto v = a[i + k + len / 2] * wn;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
        wn *= w;
      }
    }
  }
}

// Welch PSD (Hann, 50 % overlap) of x[begin, end); bin k is k * rate / n Hz.
std::vector<double> Welch(const std::vector<double>& x, std::size_t begin, std::size_t end,
                          std::size_t n) {
  std::vector<double> psd(n / 2 + 1, 0.0);
  for (std::size_t start = begin; start + n <= end; start += n / 2) {
    double mean = 0.0;
    for (std::size_t i = 0; i < n; ++i) mean += x[start + i];
    mean /= static_cast<double>(n);
    std::vector<std::complex<double>> v(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double w =
          0.5 - 0.5 * std::cos(2.0 * kPi * static_cast<double>(i) / static_cast<double>(n));
      v[i] = (x[start + i] - mean) * w;
    }
    Fft(v);
    for (std::size_t k = 0; k <= n / 2; ++k) psd[k] += std::norm(v[k]);
  }
  return psd;
}

struct SpectrumFacts {
  double in_band_fraction;  // of the power outside the hum band
  double median_hz;
  double mean_hz;
};

SpectrumFacts Facts(const std::vector<double>& psd, double rate_hz, double hum_hz) {
  const double bin_hz = rate_hz / (2.0 * static_cast<double>(psd.size() - 1));
  double total = 0.0, in_band = 0.0, moment = 0.0;
  std::vector<double> kept(psd.size(), 0.0);
  for (std::size_t k = 1; k < psd.size(); ++k) {
    const double f = static_cast<double>(k) * bin_hz;
    if (hum_hz > 0.0 && std::abs(f - hum_hz) <= 3.0) continue;
    kept[k] = psd[k];
    total += psd[k];
    moment += psd[k] * f;
    if (f >= 20.0 && f <= 450.0) in_band += psd[k];
  }
  double cumulative = 0.0, median = 0.0;
  for (std::size_t k = 1; k < kept.size(); ++k) {
    cumulative += kept[k];
    if (cumulative >= total / 2.0) {
      median = static_cast<double>(k) * bin_hz;
      break;
    }
  }
  return {in_band / total, median, moment / total};
}

TEST(EmgSynth, SameSeedSameBytesOtherSeedOtherSamples) {
  SynthSettings s;  // the schema's defaults: hum, noise, artefacts all on
  s.channel_count = 2;
  s.artefact_rate_per_s = 1.0;
  s.phases = {Phase(1, 0, 0), Phase(2, 0, 0.8), Phase(2, 0.8, 0.8), Phase(1, 0.3, 0.3, 1)};
  auto stream = [](const SynthSettings& settings) {
    EmgSynth synth(settings);
    std::vector<std::uint8_t> bytes;
    std::uint16_t counts[2];
    FrameHeader header;
    header.channel_count = 2;
    header.adc_bits = settings.adc_bits;
    for (std::uint32_t seq = 0; seq < 6000; ++seq) {
      header.flags = synth.Next(counts) ? kFlagClipped : 0;
      header.seq = seq;
      FrameBuffer frame;
      EXPECT_TRUE(EncodeFrame(header, counts, frame));
      bytes.insert(bytes.end(), frame.bytes.begin(),
                   frame.bytes.begin() + static_cast<long>(frame.size));
    }
    return bytes;
  };
  const auto first = stream(s);
  EXPECT_EQ(first, stream(s));
  s.seed = 2;
  const auto other = stream(s);
  ASSERT_EQ(other.size(), first.size());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < first.size(); ++i) differing += first[i] != other[i];
  EXPECT_GT(differing, first.size() / 20);
}

TEST(EmgSynth, SpectrumLiesInTheBandApartFromTheHumLine) {
  SynthSettings s = Quiet();
  s.hum_amplitude_counts = 50;
  s.rest_noise_counts = 1;
  s.phases = {Phase(30, 0.5, 0.5)};
  const std::vector<double> x = Generate(s, 30);
  const std::vector<double> psd = Welch(x, 0, x.size(), 1024);
  const SpectrumFacts facts = Facts(psd, 1000, 60);
  EXPECT_GT(facts.in_band_fraction, 0.97);
  EXPECT_GT(facts.median_hz, 70.0);
  EXPECT_LT(facts.median_hz, 115.0);
  EXPECT_GT(facts.mean_hz, 90.0);
  EXPECT_LT(facts.mean_hz, 130.0);
  // The hum is a line: the 60 Hz bin stands far above the EMG around it.
  const std::size_t hum_bin = static_cast<std::size_t>(std::lround(60.0 * 1024 / 1000));
  const double around = 0.5 * (psd[hum_bin - 8] + psd[hum_bin + 8]);
  EXPECT_GT(psd[hum_bin], 5.0 * around);
  // Little below 20 Hz or above 450 Hz: the 4th-order band edges.
  double low = 0.0, high = 0.0, all = 0.0;
  for (std::size_t k = 1; k < psd.size(); ++k) {
    const double f = static_cast<double>(k) * 1000.0 / 1024.0;
    all += psd[k];
    if (f < 15.0) low += psd[k];
    if (f > 470.0) high += psd[k];
  }
  EXPECT_LT(low / all, 0.01);
  EXPECT_LT(high / all, 0.01);
}

TEST(EmgSynth, SpectrumIsCloseToTheRealRecordingsBursts) {
  const std::string path = std::string(TENTACLE_SOURCE_DIR) + "/tests/data/biosppy-emg_1.txt";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is not in the tree yet";
  const AdcRecording real = ReadAdcRecording(path);
  std::vector<double> x(real.counts.begin(), real.counts.end());
  // The three bursts (tests/data/README.md), 256-point Welch summed over them.
  std::vector<double> real_psd(129, 0.0);
  for (auto [begin, end] : {std::pair<std::size_t, std::size_t>{1460, 1860},
                            {15450, 17200},
                            {25600, 25900},
                            {26400, 26700}}) {
    const auto part = Welch(x, begin, end, 256);
    for (std::size_t k = 0; k < part.size(); ++k) real_psd[k] += part[k];
  }
  const SpectrumFacts real_facts = Facts(real_psd, 1000, 0);
  SynthSettings s = Quiet();
  s.phases = {Phase(20, 0.6, 0.6)};
  const std::vector<double> y = Generate(s, 20);
  const SpectrumFacts synth_facts = Facts(Welch(y, 0, y.size(), 256), 1000, 0);
  EXPECT_NEAR(synth_facts.median_hz, real_facts.median_hz, 15.0);
  EXPECT_NEAR(synth_facts.mean_hz, real_facts.mean_hz, 15.0);
  EXPECT_GT(real_facts.in_band_fraction, 0.95);
  EXPECT_GT(synth_facts.in_band_fraction, 0.95);
}

struct Tracking {
  double worst_low;   // smallest measured / expected RMS over the windows
  double worst_high;  // largest
  double mean_ratio;
  double correlation;
};

// RMS of (counts - DC) in consecutive windows against sqrt(mvc^2 mean(a^2) + noise^2 + q^2).
Tracking TrackProfile(const SynthSettings& s, const std::vector<double>& x, std::size_t window) {
  Tracking t{1e9, 0.0, 0.0, 0.0};
  double sum_xy = 0, sum_xx = 0, sum_yy = 0, sum_x = 0, sum_y = 0;
  int windows = 0;
  for (std::size_t begin = 0; begin + window <= x.size(); begin += window) {
    double mean_a2 = 0.0;
    for (std::size_t i = begin; i < begin + window; ++i) {
      const double a = ActivationAt(s.phases, 0, static_cast<double>(i) / s.sample_rate_hz);
      mean_a2 += a * a;
    }
    mean_a2 /= static_cast<double>(window);
    const double expected = std::sqrt(s.mvc_amplitude_counts * s.mvc_amplitude_counts * mean_a2 +
                                      s.rest_noise_counts * s.rest_noise_counts + 1.0 / 12.0);
    const double measured = Rms(x, begin, begin + window, s.dc_offset_counts);
    t.worst_low = std::min(t.worst_low, measured / expected);
    t.worst_high = std::max(t.worst_high, measured / expected);
    t.mean_ratio += measured / expected;
    sum_x += expected;
    sum_y += measured;
    sum_xx += expected * expected;
    sum_yy += measured * measured;
    sum_xy += expected * measured;
    ++windows;
  }
  const double n = windows;
  t.mean_ratio /= n;
  t.correlation = (n * sum_xy - sum_x * sum_y) /
                  std::sqrt((n * sum_xx - sum_x * sum_x) * (n * sum_yy - sum_y * sum_y));
  return t;
}

SynthSettings ProfileSettings() {
  SynthSettings s = Quiet();
  s.rest_noise_counts = 2;
  s.phases = {Phase(1, 0, 0), Phase(4, 0, 1), Phase(2, 1, 1), Phase(2, 1, 0.2), Phase(3, 0, 0)};
  return s;
}

TEST(EmgSynth, RmsFollowsTheActivationProfileExactlyWithoutFluctuation) {
  SynthSettings s = ProfileSettings();
  s.amplitude_fluctuation = 0.0;
  const std::vector<double> x = Generate(s, 12);
  const Tracking t = TrackProfile(s, x, 500);
  EXPECT_GT(t.worst_low, 0.85);
  EXPECT_LT(t.worst_high, 1.15);
  EXPECT_NEAR(t.mean_ratio, 1.0, 0.03);
  EXPECT_GT(t.correlation, 0.995);
  // At rest only the electrode noise and the quantiser remain.
  EXPECT_NEAR(Rms(x, 0, 1000, s.dc_offset_counts), 2.0, 0.3);
}

TEST(EmgSynth, RmsFollowsTheActivationProfileWithTheDefaultFluctuation) {
  const SynthSettings s = ProfileSettings();
  const std::vector<double> x = Generate(s, 12);
  const Tracking t = TrackProfile(s, x, 1000);
  EXPECT_GT(t.worst_low, 0.7);
  EXPECT_LT(t.worst_high, 1.4);
  EXPECT_NEAR(t.mean_ratio, 1.0, 0.12);
  EXPECT_GT(t.correlation, 0.95);
}

TEST(EmgSynth, FatigueRaisesTheAmplitudeAboveTheThresholdOnly) {
  SynthSettings s = Quiet();
  s.fatigue_per_s = 0.05;
  s.amplitude_fluctuation = 0.0;  // the mechanism alone
  s.phases = {Phase(10, 0.5, 0.5), Phase(10, 0.2, 0.2)};
  EmgSynth synth(s);
  const std::vector<double> x = Generate(s, 20, 0, &synth);
  const double first = Rms(x, 0, 2000, s.dc_offset_counts);
  const double last = Rms(x, 8000, 10000, s.dc_offset_counts);
  EXPECT_NEAR(last / first, (1.0 + 0.05 * 9.0) / (1.0 + 0.05 * 1.0), 0.08);
  // Below 0.3 the gain stays where fatigue left it.
  EXPECT_NEAR(synth.fatigue_gain(0), 1.5, 0.01);
}

TEST(EmgSynth, ClippingStaysWithinTheAdcRange) {
  SynthSettings s;
  s.adc_bits = 10;
  s.mvc_amplitude_counts = 2000;
  s.phases = {Phase(2, 1, 1)};
  EmgSynth synth(s);
  std::uint16_t count = 0;
  int rail_flags = 0;
  std::uint16_t lowest = 65535, highest = 0;
  for (int i = 0; i < 2000; ++i) {
    rail_flags += synth.Next(&count);
    ASSERT_LE(count, 1023);
    lowest = std::min(lowest, count);
    highest = std::max(highest, count);
  }
  EXPECT_EQ(lowest, 0);
  EXPECT_EQ(highest, 1023);
  EXPECT_GT(synth.clipped_samples(), 200u);
  EXPECT_GE(rail_flags, static_cast<int>(synth.clipped_samples()));
  EXPECT_EQ(synth.max_count(), 1023);
}

TEST(EmgSynth, DcOffsetAndHum) {
  SynthSettings s = Quiet();
  std::vector<double> x = Generate(s, 1);
  for (double v : x) ASSERT_EQ(v, 2048.0);
  s.hum_amplitude_counts = 10;
  s.hum_frequency_hz = 50;
  x = Generate(s, 2);
  double re = 0.0, im = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    ASSERT_LE(std::abs(x[i] - 2048.0), 10.5);
    re += (x[i] - 2048.0) * std::cos(2.0 * kPi * 50.0 * static_cast<double>(i) / 1000.0);
    im += (x[i] - 2048.0) * std::sin(2.0 * kPi * 50.0 * static_cast<double>(i) / 1000.0);
  }
  const double amplitude = 2.0 * std::hypot(re, im) / static_cast<double>(x.size());
  EXPECT_NEAR(amplitude, 10.0, 0.3);
}

TEST(EmgSynth, MotionArtefactsAreRareLowFrequencyTransients) {
  SynthSettings s = Quiet();
  s.artefact_rate_per_s = 2.0;
  s.artefact_amplitude_counts = 300;
  EmgSynth synth(s);
  const std::vector<double> x = Generate(s, 60, 0, &synth);
  EXPECT_GT(synth.artefacts_started(), 80u);  // Poisson, mean 120
  EXPECT_LT(synth.artefacts_started(), 160u);
  double peak = 0.0;
  for (double v : x) peak = std::max(peak, std::abs(v - 2048.0));
  EXPECT_GT(peak, 150.0);
  EXPECT_LT(peak, 4 * 300.0);
  const std::vector<double> psd = Welch(x, 0, x.size(), 4096);
  double low = 0.0, all = 0.0;
  for (std::size_t k = 1; k < psd.size(); ++k) {
    all += psd[k];
    if (static_cast<double>(k) * 1000.0 / 4096.0 < 20.0) low += psd[k];
  }
  EXPECT_GT(low / all, 0.9);
}

TEST(EmgSynth, ChannelsAreIndependentAndFollowTheirOwnPhases) {
  SynthSettings s = Quiet();
  s.channel_count = 2;
  s.phases = {Phase(3, 0.5, 0.5, 0), Phase(1, 0, 0, 1), Phase(2, 0.5, 0.5, 1)};
  const std::vector<double> a = Generate(s, 3, 0);
  const std::vector<double> b = Generate(s, 3, 1);
  EXPECT_LT(Rms(b, 0, 1000, 2048), 1.0);  // channel 1 rests for its first second
  EXPECT_GT(Rms(b, 1000, 3000, 2048), 40.0);
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t i = 1000; i < 3000; ++i) {
    ab += (a[i] - 2048) * (b[i] - 2048);
    aa += (a[i] - 2048) * (a[i] - 2048);
    bb += (b[i] - 2048) * (b[i] - 2048);
  }
  EXPECT_LT(std::abs(ab / std::sqrt(aa * bb)), 0.1);
}

TEST(EmgSynth, ActivationProfile) {
  const std::vector<ActivationPhase> phases = {Phase(1, 0, 0), Phase(2, 0, 1), Phase(1, 1, 1),
                                               Phase(5, 0.4, 0.4, 1)};
  EXPECT_DOUBLE_EQ(ActivationAt(phases, 0, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(ActivationAt(phases, 0, 2.0), 0.5);
  EXPECT_DOUBLE_EQ(ActivationAt(phases, 0, 3.5), 1.0);
  EXPECT_DOUBLE_EQ(ActivationAt(phases, 0, 4.5), 0.0);  // the session is over: rest
  EXPECT_DOUBLE_EQ(ActivationAt(phases, 1, 0.1), 0.4);  // channels run their own timelines
  EXPECT_DOUBLE_EQ(SessionDuration(phases), 5.0);
  SynthSettings s = Quiet();
  s.phases = {phases[0], phases[1], phases[2]};
  EmgSynth synth(s);
  std::uint16_t count;
  for (int i = 0; i <= 2000; ++i) synth.Next(&count);
  EXPECT_NEAR(synth.activation(0), 0.5, 1e-9);
}

TEST(EmgSynth, OperatorPacedPhasesHoldUntilAdvanced) {
  SynthSettings s = Quiet();
  s.channel_count = 2;
  s.phases = {Phase(1, 0, 0), Phase(0.5, 0, 1), Phase(1, 0.2, 0.2), Phase(1, 0.7, 0.7, 1)};
  EmgSynth synth(s);
  synth.set_operator_paced(true);
  std::uint16_t counts[2];
  for (int i = 0; i < 3000; ++i) synth.Next(counts);  // 3 s: three times the first phase
  EXPECT_EQ(synth.phase_index(0), 0u);
  EXPECT_DOUBLE_EQ(synth.activation(0), 0.0);
  EXPECT_DOUBLE_EQ(synth.activation(1), 0.7);  // channel 1's only phase holds too
  synth.AdvancePhase();
  synth.Next(counts);
  EXPECT_EQ(synth.phase_index(0), 1u);
  EXPECT_EQ(synth.phase_index(1), 1u);  // channel 1 is past its last phase: rest
  EXPECT_DOUBLE_EQ(synth.activation(1), 0.0);
  for (int i = 0; i < 250; ++i) synth.Next(counts);  // the ramp starts where it was advanced
  EXPECT_NEAR(synth.activation(0), 0.5, 1e-9);
  for (int i = 0; i < 2000; ++i) synth.Next(counts);  // and holds its end past its duration
  EXPECT_DOUBLE_EQ(synth.activation(0), 1.0);
  synth.AdvancePhase();
  synth.AdvancePhase();  // twice before one sample is one advance
  synth.Next(counts);
  EXPECT_EQ(synth.phase_index(0), 2u);
  EXPECT_DOUBLE_EQ(synth.activation(0), 0.2);
  synth.AdvancePhase();
  synth.Next(counts);
  synth.AdvancePhase();  // past the last phase: stays at rest
  synth.Next(counts);
  EXPECT_EQ(synth.phase_index(0), 3u);
  EXPECT_DOUBLE_EQ(synth.activation(0), 0.0);

  EmgSynth clocked(s);  // not paced: AdvancePhase does nothing, the clock runs the phases
  clocked.AdvancePhase();
  clocked.Next(counts);
  EXPECT_EQ(clocked.phase_index(0), 0u);
  for (int i = 0; i < 1600; ++i) clocked.Next(counts);
  EXPECT_EQ(clocked.phase_index(0), 2u);
}

TEST(EmgSynth, InvalidSettingsAreRefused) {
  SynthSettings s;
  s.channel_count = 0;
  EXPECT_THROW(EmgSynth{s}, std::invalid_argument);
  s = SynthSettings();
  s.band_high_hz = 600;
  EXPECT_NE(ValidateSynthSettings(s).find("emg.band_high_hz"), std::string::npos);
  s = SynthSettings();
  s.phases = {Phase(1, 0, 0, 3)};
  EXPECT_EQ(ValidateSynthSettings(s), "phases[0].channel: 3 but the board has 1 channel(s)");
}

}  // namespace
}  // namespace tentacle::board
