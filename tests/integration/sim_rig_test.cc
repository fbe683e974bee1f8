// The whole loop as separate processes on loopback: tentacle-launch runs the sim-rig manifest
// (simulated EMG board, servos and tactor band on ptys; sensing, control, actuation, detection,
// haptics; the scripted session) on its own domain, and the session's JSON summary is checked.
//   grasp:      calibration accepted, motion only after it, contact with the 200 g cylinder
//               detected within 100 ms, every zone visited with the tactors cumulative, the
//               stop at maximum coiling, EMG-to-bus latency p99 in milliseconds.
//   free coil:  a noisy user coiling to the stop with no object: no contact reported.
//   both:       no deadline missed and no sample lost in steady state.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "json_file.h"
#include "process.h"

namespace tentacle::testing {
namespace {

nlohmann::json RunRig(const std::string& scenario, const std::string& domain,
                      const std::string& name) {
  const std::string run_dir = ::testing::TempDir() + "/sim_rig_" + name;
  std::filesystem::remove_all(run_dir);
  const std::string summary = run_dir + "/summary.json";
  ChildProcess launch(BinPath("tentacle-launch"),
                      {std::string(TENTACLE_SOURCE_DIR) + "/deploy/sim-rig/manifest.txtpb",
                       "--domain", domain, "--run-dir", run_dir, "--summary-json", summary},
                      {"SCENARIO=" + std::string(TENTACLE_SOURCE_DIR) + "/deploy/scenarios/" +
                       scenario},
                      run_dir + ".stderr");
  auto status = launch.Wait(std::chrono::seconds(150));
  EXPECT_TRUE(status.has_value()) << "the rig did not finish in 150 s";
  auto document = ReadJsonFile(summary);
  if (!document) {
    ADD_FAILURE() << "no summary; the rig's output:\n" << Tail(launch.AllLines(), 6000);
    return nlohmann::json::object();
  }
  nlohmann::json result = *document;
  std::printf("%s summary: %s\n", name.c_str(), result.dump().c_str());
  return result;
}

TEST(SimRig, GraspOfThePapersCylinder) {
  nlohmann::json s = RunRig("sim_rig_grasp.txtpb", "64", "grasp");
  ASSERT_FALSE(s.empty());
  EXPECT_EQ(s["calibration"], "accepted");
  EXPECT_EQ(s["contact_detected"], true);
  ASSERT_TRUE(s["contact_detection_delay_ms"].is_number());
  EXPECT_GE(s["contact_detection_delay_ms"].get<double>(), 0.0);
  EXPECT_LE(s["contact_detection_delay_ms"].get<double>(), 100.0);
  EXPECT_EQ(s["false_contacts"], 0);
  EXPECT_EQ(s["zones_visited"], nlohmann::json({0, 1, 2, 3}));
  EXPECT_EQ(s["max_active_tactors"], 3);
  // The stop at maximum coiling (600 deg) holds, with the servo's deceleration.
  EXPECT_GE(s["max_rotation_deg"].get<double>(), 590.0);
  EXPECT_LE(s["max_rotation_deg"].get<double>(), 612.0);
  // Motion starts on threshold crossings only: one coil, one uncoil.
  EXPECT_EQ(s["response_latency_ms"]["trials"], 2);
  EXPECT_LT(s["response_latency_ms"]["max"].get<double>(), 20.0);
  EXPECT_LT(s["emg_to_bus_latency_ms"]["p99"].get<double>(), 10.0);
  // Steady state (after calibration): every stream met its deadline, nothing was lost.
  EXPECT_EQ(s["deadline_misses_steady_state"], 0) << s["misses_by_endpoint"].dump();
  EXPECT_EQ(s["samples_lost"], 0) << s["misses_by_endpoint"].dump();
}

TEST(SimRig, NoisyFreeCoilReportsNoContact) {
  nlohmann::json s = RunRig("sim_rig_free_coil_noisy.txtpb", "65", "free_coil");
  ASSERT_FALSE(s.empty());
  EXPECT_EQ(s["calibration"], "accepted");
  EXPECT_EQ(s["object_present"], false);
  EXPECT_EQ(s["contact_detected"], false);
  EXPECT_EQ(s["false_contacts"], 0);
  EXPECT_GE(s["max_rotation_deg"].get<double>(), 590.0);
  EXPECT_LE(s["max_rotation_deg"].get<double>(), 612.0);
  EXPECT_EQ(s["deadline_misses_steady_state"], 0) << s["misses_by_endpoint"].dump();
  EXPECT_EQ(s["samples_lost"], 0) << s["misses_by_endpoint"].dump();
}

}  // namespace
}  // namespace tentacle::testing
