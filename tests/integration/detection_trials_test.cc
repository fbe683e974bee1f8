// The paper's contact-detection experiment on the whole rig (domain 69): 20 seeded runs of
// deploy/sim-rig with the short grasp_trial scenario (stored profiles, coil onto the 200 g,
// 4.7 cm cylinder). Every run is a fresh rig, every service and simulator its own process; SEED
// changes the simulated EMG and the servos' current noise. In at least 19 of the 20 runs the
// contact must be detected within 100 ms of the simulated contact, with no false contact; in
// every run with a detection the contact cue must reach the band within 50 ms of it, once.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "json_file.h"
#include "process.h"

namespace tentacle::testing {
namespace {

constexpr int kRuns = 20;
constexpr int kRequired = 19;
constexpr double kWithinMs = 100.0;

// Profiles of user "sim" as the rig's own calibration stores them for this simulated user
// (rest about 3 counts, MVC about 146 counts of the envelope).
void WriteProfiles(const std::string& run_dir) {
  std::filesystem::create_directories(run_dir + "/profiles/sim");
  for (int channel = 0; channel < 2; ++channel) {
    std::ofstream out(run_dir + "/profiles/sim/channel" + std::to_string(channel) + ".txtpb");
    out << "user: \"sim\" channel: " << channel
        << " method: MVC rest_level: 3.0 rest_spread: 0.3 reference_level: 146"
           " reference_activation: 1\n";
  }
}

nlohmann::json RunTrial(int seed) {
  const std::string run_dir = ::testing::TempDir() + "/detection_trial_" + std::to_string(seed);
  std::filesystem::remove_all(run_dir);
  WriteProfiles(run_dir);
  // The rig is up within a second; the board's stream starts 2.5 s after the launch.
  const auto t0_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                         std::chrono::system_clock::now().time_since_epoch())
                         .count() +
                     2'500'000'000LL;
  ChildProcess launch(
      BinPath("tentacle-launch"),
      {std::string(TENTACLE_SOURCE_DIR) + "/deploy/sim-rig/manifest.txtpb", "--domain", "69",
       "--run-dir", run_dir, "--summary-json", run_dir + "/summary.json", "--start-at-ns",
       std::to_string(t0_ns)},
      {"SCENARIO=" + std::string(TENTACLE_SOURCE_DIR) + "/deploy/scenarios/grasp_trial.txtpb",
       "SEED=" + std::to_string(seed), "RECORDINGS_DIR=" + run_dir},
      run_dir + ".stderr");
  const auto status = launch.Wait(std::chrono::seconds(60));
  EXPECT_TRUE(status.has_value()) << "seed " << seed << ": the rig did not finish in 60 s";
  auto summary = ReadJsonFile(run_dir + "/summary.json");
  if (!summary) {
    ADD_FAILURE() << "seed " << seed << ": no summary; the rig's output:\n"
                  << Tail(launch.AllLines(), 4000);
    return nlohmann::json::object();
  }
  return *summary;
}

// "min / median / max" of `values`, sorted in place.
std::string Spread(std::vector<double>& values) {
  if (values.empty()) return "none";
  std::sort(values.begin(), values.end());
  char text[96];
  std::snprintf(text, sizeof(text), "min %.1f, median %.1f, max %.1f", values.front(),
                values[values.size() / 2], values.back());
  return text;
}

TEST(DetectionTrials, TwentySeededGraspsDetectTheContactWithin100ms) {
  int successes = 0;
  std::vector<double> delays, cue_latencies, grip_steady, grip_max;
  for (int seed = 1; seed <= kRuns; ++seed) {
    const nlohmann::json s = RunTrial(seed);
    const bool ran = !s.empty() && s["calibration"] == "stored profile";
    EXPECT_TRUE(ran) << "seed " << seed << ": " << s.dump();
    const bool detected =
        ran && s["contact_detected"] == true && s["contact_detection_delay_ms"].is_number();
    const double delay_ms = detected ? s["contact_detection_delay_ms"].get<double>() : -1.0;
    const int false_contacts = ran ? s["false_contacts"].get<int>() : -1;
    const bool success =
        detected && delay_ms >= 0.0 && delay_ms <= kWithinMs && false_contacts == 0;
    successes += success;
    if (detected) delays.push_back(delay_ms);
    double cue_ms = -1.0, steady_ma = -1.0;
    if (detected) {
      // The wearer is told at once, and once.
      EXPECT_TRUE(s["contact_cue_latency_ms"].is_number()) << "seed " << seed << ": no cue";
      if (s["contact_cue_latency_ms"].is_number()) {
        cue_ms = s["contact_cue_latency_ms"].get<double>();
        cue_latencies.push_back(cue_ms);
        EXPECT_LE(cue_ms, 50.0) << "seed " << seed;
      }
      EXPECT_EQ(s["contact_cues"], 1) << "seed " << seed;
      if (s["grip_current_ma"].is_object()) {
        grip_max.push_back(s["grip_current_ma"]["max"].get<double>());
        if (s["grip_current_ma"]["steady"].is_number()) {
          steady_ma = s["grip_current_ma"]["steady"].get<double>();
          grip_steady.push_back(steady_ma);
        }
      }
      EXPECT_EQ(s["servo_overloads"], 0) << "seed " << seed;
    }
    std::printf("seed %2d: %s, delay %7.1f ms, false contacts %d, cue %5.1f ms, grip %5.0f mA\n",
                seed, success ? "detected" : "MISSED  ", delay_ms, false_contacts, cue_ms,
                steady_ma);
    std::fflush(stdout);
  }
  std::sort(delays.begin(), delays.end());
  if (!delays.empty()) {
    double sum = 0;
    for (double d : delays) sum += d;
    std::printf(
        "%d of %d runs detected within %.0f ms; delay min %.1f, median %.1f, mean %.1f, "
        "max %.1f ms\n",
        successes, kRuns, kWithinMs, delays.front(), delays[delays.size() / 2],
        sum / static_cast<double>(delays.size()), delays.back());
  }
  std::printf("contact cue latency (ms): %s\n", Spread(cue_latencies).c_str());
  std::printf("grip current over the hold (mA): %s; maximum: %s\n", Spread(grip_steady).c_str(),
              Spread(grip_max).c_str());
  EXPECT_GE(successes, kRequired);
}

}  // namespace
}  // namespace tentacle::testing
