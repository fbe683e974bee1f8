// The shipped scenario services/sim_emg/scenarios/biosppy_like.txtpb against the real recording
// it imitates (tests/data/biosppy-emg_1.txt, when the tree has it): the same analysis on both,
// burst and rest RMS in the 20-450 Hz band, and the offset.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "tentacle/board/adc_recording.h"
#include "tentacle/board/emg_synth.h"
#include "tentacle/board/scenario_settings.h"
#include "tentacle/dsp/filter_design.h"

namespace tentacle::board {
namespace {

const std::string kScenario =
    std::string(TENTACLE_SOURCE_DIR) + "/services/sim_emg/scenarios/biosppy_like.txtpb";
const std::string kRecording = std::string(TENTACLE_SOURCE_DIR) + "/tests/data/biosppy-emg_1.txt";

// 4th-order Butterworth 20-450 Hz, run forward then backward (zero phase), mean removed.
std::vector<double> BandPass(const std::vector<double>& x) {
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  std::vector<double> y;
  for (double v : x) y.push_back(v - mean);
  for (int pass = 0; pass < 2; ++pass) {
    dsp::SosCascade band = dsp::DesignButterworthHighPass(4, 20, 1000);
    band.Append(dsp::DesignButterworthLowPass(4, 450, 1000));
    for (double& v : y) v = band.Process(v);
    std::reverse(y.begin(), y.end());
  }
  return y;
}

double Rms(const std::vector<double>& y, double from_s, double to_s) {
  const auto a = static_cast<std::size_t>(from_s * 1000), b = static_cast<std::size_t>(to_s * 1000);
  double sum = 0.0;
  for (std::size_t i = a; i < b; ++i) sum += y[i] * y[i];
  return std::sqrt(sum / static_cast<double>(b - a));
}

TEST(SyntheticVsReal, TheShippedScenarioLoads) {
  const SynthSettings s = LoadSynthSettings(kScenario);
  EXPECT_EQ(s.adc_bits, 12);
  EXPECT_NEAR(SessionDuration(s.phases), 63.88, 1e-6);
}

TEST(SyntheticVsReal, BurstAndRestLevelsMatchTheRecording) {
  if (!std::filesystem::exists(kRecording)) GTEST_SKIP() << kRecording << " is not in the tree";
  const AdcRecording real = ReadAdcRecording(kRecording);
  std::vector<double> x(real.counts.begin(), real.counts.end());
  EmgSynth synth(LoadSynthSettings(kScenario));
  std::vector<double> y;
  std::uint16_t count = 0;
  double synth_mean = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    synth.Next(&count);
    y.push_back(count);
    synth_mean += count;
  }
  synth_mean /= static_cast<double>(y.size());
  double real_mean = 0.0;
  for (double v : x) real_mean += v;
  real_mean /= static_cast<double>(x.size());
  EXPECT_NEAR(synth_mean, real_mean, 2.0);

  const std::vector<double> real_band = BandPass(x), synth_band = BandPass(y);
  struct Window {
    double from_s, to_s, tolerance;
  };
  // Bursts within 25 % (the amplitude fluctuation is random), rest within 20 %.
  for (const Window& w :
       {Window{1.46, 1.86, 0.25}, Window{15.45, 17.2, 0.25}, Window{25.6, 25.9, 0.25},
        Window{26.4, 26.7, 0.25}, Window{3, 14, 0.2}, Window{30, 34, 0.2}}) {
    const double r = Rms(real_band, w.from_s, w.to_s), s = Rms(synth_band, w.from_s, w.to_s);
    EXPECT_NEAR(s / r, 1.0, w.tolerance)
        << w.from_s << "-" << w.to_s << " s: real " << r << ", synthetic " << s;
  }
}

}  // namespace
}  // namespace tentacle::board
