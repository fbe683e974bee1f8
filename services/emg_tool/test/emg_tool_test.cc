// Runs the real tentacle-emg binary, as a process, on the real recording in tests/data: the
// three bursts the data's README describes are found by the burst rule of
// tentacle::emg::FindBursts (docs/emg.md), each onset at most 150 ms after the README's, nothing
// is reported in the low-level stretches between them, and the lag of the causal chain against a
// zero-phase reference is measured and printed. Calibration, CSV input and bad inputs and command
// lines are in emg_tool_input_test.cc.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

#include "emg_tool_test_util.h"
#include "tentacle/dsp/filter_design.h"
#include "tentacle/emg/burst_finder.h"
#include "tentacle/emg/recording_reader.h"

namespace tentacle::emg::emg_tool_test {
namespace {

// From tests/data/README.md: onsets, ends and zero-phase 5 Hz envelope peaks of the bursts.
constexpr double kReadmeOnsetS[] = {1.46, 15.45, 25.6};
constexpr double kReadmeEndS[] = {1.86, 17.2, 26.7};
constexpr double kReadmePeak[] = {84.0, 124.0, 93.0};
constexpr double kMaxOnsetLagS = 0.150;
// Stretches of low-level activity that must not be reported as bursts.
constexpr double kQuietS[][2] = {{22.0, 24.0}, {35.0, 41.0}, {44.0, 46.0}};

// The zero-phase reference the README's figures come from: 20-450 Hz band-pass run forwards and
// backwards, rectified, and a 5 Hz envelope run forwards and backwards (no lag by construction).
std::vector<double> ZeroPhaseEnvelope(const std::vector<double>& raw, double fs) {
  auto filtfilt = [](dsp::SosCascade cascade, std::vector<double> x) {
    for (double& v : x) v = cascade.Process(v);
    cascade.Reset();
    std::reverse(x.begin(), x.end());
    for (double& v : x) v = cascade.Process(v);
    std::reverse(x.begin(), x.end());
    return x;
  };
  double mean = 0.0;
  for (double v : raw) mean += v;
  mean /= static_cast<double>(raw.size());
  std::vector<double> x(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) x[i] = raw[i] - mean;
  dsp::SosCascade band = dsp::DesignButterworthHighPass(4, 20.0, fs);
  band.Append(dsp::DesignButterworthLowPass(4, 450.0, fs));
  x = filtfilt(band, x);
  for (double& v : x) v = std::fabs(v);
  return filtfilt(dsp::DesignButterworthLowPass(2, 5.0, fs), x);
}

// Lag (s) in 0..max_lag_s maximising the correlation of `delayed` with `reference`.
double CrossCorrelationLag(const std::vector<double>& reference, const std::vector<double>& delayed,
                           double fs, double max_lag_s) {
  auto centred = [](const std::vector<double>& v) {
    double mean = 0.0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    std::vector<double> out(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i] - mean;
    return out;
  };
  const std::vector<double> a = centred(reference);
  const std::vector<double> b = centred(delayed);
  const auto max_lag = static_cast<std::size_t>(max_lag_s * fs);
  std::size_t best_lag = 0;
  double best = -1e300;
  for (std::size_t lag = 0; lag <= max_lag; ++lag) {
    double sum = 0.0;
    for (std::size_t i = 0; i + lag < b.size(); ++i) sum += a[i] * b[i + lag];
    if (sum > best) {
      best = sum;
      best_lag = lag;
    }
  }
  return static_cast<double>(best_lag) / fs;
}

double MaxIn(const std::vector<double>& v, double fs, double from_s, double to_s) {
  const auto from = static_cast<std::size_t>(from_s * fs);
  const auto to = std::min(v.size(), static_cast<std::size_t>(to_s * fs));
  return *std::max_element(v.begin() + static_cast<std::ptrdiff_t>(from),
                           v.begin() + static_cast<std::ptrdiff_t>(to));
}

TEST_F(EmgToolTest, FindsTheThreeBurstsOfTheRealRecordingWithinTheLagBudget) {
  constexpr double kFs = 1000.0;
  const Recording recording = ReadRecording(kRecording);
  const std::vector<double> reference_envelope = ZeroPhaseEnvelope(recording.samples, kFs);
  const BurstAnalysis reference = FindBursts(reference_envelope, kFs);
  ASSERT_EQ(reference.bursts.size(), 3u);

  for (const std::string& envelope : std::vector<std::string>{"rms", "lowpass"}) {
    SCOPED_TRACE("--envelope " + envelope);
    const std::string output = Path("real-" + envelope + ".csv");
    const ToolRun run = Tool(
        {"--input", kRecording, "--output", output, "--envelope", envelope, "--log-level", "warn"});
    ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
    const Table table = ParseCsv(ReadLines(output));
    ASSERT_EQ(table.header, "t_s,raw,filtered,envelope");
    ASSERT_EQ(table.columns.size(), 4u);
    ASSERT_EQ(table.columns[3].size(), 63880u);
    EXPECT_NEAR(table.columns[0][63879], 63.879, 1e-9);
    EXPECT_EQ(table.columns[1], recording.samples);
    const std::vector<double>& env = table.columns[3];

    const BurstAnalysis causal = FindBursts(env, kFs);
    std::printf("[%s] rest %.2f, peak %.1f, detection level %.1f, edge level %.1f\n",
                envelope.c_str(), causal.rest_level, causal.peak_level, causal.detection_level,
                causal.edge_level);
    ASSERT_EQ(causal.bursts.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
      const Burst& b = causal.bursts[i];
      const Burst& r = reference.bursts[i];
      const double lag_vs_readme_s = b.onset_s - kReadmeOnsetS[i];
      std::printf(
          "[%s] burst %zu: %.3f-%.3f s, peak %.1f at %.3f s | README onset %.2f s: %+.0f ms | "
          "zero-phase reference %.3f-%.3f s, peak %.1f: onset lag %+.0f ms\n",
          envelope.c_str(), i + 1, b.onset_s, b.offset_s, b.peak, b.peak_s, kReadmeOnsetS[i],
          1e3 * lag_vs_readme_s, r.onset_s, r.offset_s, r.peak, 1e3 * (b.onset_s - r.onset_s));
      EXPECT_LE(lag_vs_readme_s, kMaxOnsetLagS) << "burst " << i + 1;
      EXPECT_GE(lag_vs_readme_s, -0.05) << "burst " << i + 1 << " starts before the README's";
      EXPECT_NEAR(b.offset_s, kReadmeEndS[i], 0.3) << "burst " << i + 1;
      // Causal: never earlier than the zero-phase reference under the same rule.
      EXPECT_GE(b.onset_s, r.onset_s) << "burst " << i + 1;
    }
    for (const auto& quiet : kQuietS) {
      const double level = MaxIn(env, kFs, quiet[0], quiet[1]);
      std::printf(
          "[%s] low-level activity %.0f-%.0f s: max %.1f = %.0f %% of the peak above rest\n",
          envelope.c_str(), quiet[0], quiet[1], level,
          100.0 * (level - causal.rest_level) / (causal.peak_level - causal.rest_level));
      EXPECT_LT(level, causal.detection_level);
    }
    const double xcorr_lag_s = CrossCorrelationLag(reference_envelope, env, kFs, 0.3);
    std::printf(
        "[%s] lag of the causal envelope behind the zero-phase reference "
        "(cross-correlation peak): %.0f ms\n",
        envelope.c_str(), 1e3 * xcorr_lag_s);
    EXPECT_GT(xcorr_lag_s, 0.0);
    EXPECT_LT(xcorr_lag_s, 0.1);
    if (envelope == "lowpass") {
      // The README's peaks and rest are of a 5 Hz envelope of the rectified signal, as this is.
      for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_NEAR(causal.bursts[i].peak, kReadmePeak[i], 0.15 * kReadmePeak[i]);
      }
      EXPECT_NEAR(causal.rest_level, 5.0, 1.0);
    }
    // The third burst is two contractions with rest between them; without merging they show.
    BurstRule no_merge;
    no_merge.merge_gap_ms = 0.0;
    const BurstAnalysis split = FindBursts(env, kFs, no_merge);
    ASSERT_EQ(split.bursts.size(), 4u);
    EXPECT_GT(split.bursts[2].onset_s, 25.5);
    EXPECT_LT(split.bursts[2].offset_s, 26.0);
    EXPECT_GT(split.bursts[3].onset_s, 26.3);
    EXPECT_LT(split.bursts[3].offset_s, 26.9);
  }
}

}  // namespace
}  // namespace tentacle::emg::emg_tool_test
