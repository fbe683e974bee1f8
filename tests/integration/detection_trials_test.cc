// The paper's contact-detection experiment on the whole rig (domain 69): 20 seeded runs of
// deploy/sim-rig with the short grasp_trial scenario (stored profiles, coil onto the 200 g,
// 4.7 cm cylinder). Every run is a fresh rig, every service and simulator its own process; SEED
// changes the simulated EMG and the servos' current noise. In at least 19 of the 20 runs the
// contact must be detected within 100 ms of the simulated contact, with no false contact.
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
       "SEED=" + std::to_string(seed)},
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

TEST(DetectionTrials, TwentySeededGraspsDetectTheContactWithin100ms) {
  int successes = 0;
  std::vector<double> delays;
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
    std::printf("seed %2d: %s, delay %7.1f ms, false contacts %d\n", seed,
                success ? "detected" : "MISSED  ", delay_ms, false_contacts);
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
  EXPECT_GE(successes, kRequired);
}

}  // namespace
}  // namespace tentacle::testing
