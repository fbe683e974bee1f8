// The whole loop as separate processes on loopback: tentacle-launch runs the sim-rig manifest
// (simulated EMG board, servos and tactor band on ptys; sensing, control, actuation, detection,
// haptics; the scripted session) on its own domain, and the session's JSON summary is checked.
//   grasp:      calibration accepted, motion only after it, contact with the 200 g cylinder
//               detected within 100 ms, the contact cue on the band within 50 ms of the
//               detection and only once (not again at the release), the user squeezing as hard
//               as they can for 4 s after the contact and the grip holding the coiling current
//               within 20 % of its 350 mA target before maximum coiling, no servo overload,
//               every zone visited with the tactors cumulative, EMG-to-bus latency p99 in ms.
//   free coil:  a noisy user coiling to the stop at maximum coiling with no object: no contact
//               reported, no cue on the band, no grip.
//   loaded:     the grasp again with a busy process beside the rig (a lab computer is never
//               idle, docs/realtime.md): the same contact, no miss, no loss, EMG-to-bus p99 2 ms.
//   all:        no deadline missed and no sample lost in steady state. A SCHED_FIFO thread of the
//               test times its own 5 ms sleeps meanwhile: when the machine itself stalls for
//               a quarter of the 20 ms deadline or longer (a virtual machine whose host
//               deschedules it stops every process at once; a kernel built without preemption
//               holds even a SCHED_FIFO thread while it finishes a system call,
//               docs/realtime.md), the misses are the machine's, and the run is made again, up to
//               three times; the last run is judged. A quarter, because a stall multiplies on
//               the way down the priorities: after it, every higher thread's backlog runs first
//               (a servo reply the stall delayed is waited for its 5 ms timeout, the next cycle
//               comes 2 ms later), so the FIFO 30 readers of the session and haptics saw 20 ms
//               gaps after stalls of 6.1 and 8.4 ms of the FIFO 90 witness, on this tree and on
//               the one before issue 11 alike (docs/realtime.md).
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "json_file.h"
#include "process.h"
#include "recording_check.h"
#include "stall_witness.h"

namespace tentacle::testing {
namespace {

nlohmann::json RunRig(const std::string& scenario, const std::string& domain,
                      const std::string& name, int busy_processes) {
  const std::string run_dir = ::testing::TempDir() + "/sim_rig_" + name;
  std::filesystem::remove_all(run_dir);
  const std::string summary = run_dir + "/summary.json";
  ChildProcess launch(
      BinPath("tentacle-launch"),
      {std::string(TENTACLE_SOURCE_DIR) + "/deploy/sim-rig/manifest.txtpb", "--domain", domain,
       "--run-dir", run_dir, "--summary-json", summary},
      {"SCENARIO=" + std::string(TENTACLE_SOURCE_DIR) + "/deploy/scenarios/" + scenario,
       "RECORDINGS_DIR=" + run_dir},
      run_dir + ".stderr");
  const auto hogs = StartBusyProcesses(busy_processes, 200);
  // The stall witness (stall_witness.h): how late its 5 ms sleeps wake up on each CPU, at worst,
  // while the rig runs. Above every thread of the rig, so it sees the machine stall, not the busy
  // processes.
  StallWitness witness;
  auto status = launch.Wait(std::chrono::seconds(150));
  witness.Stop();
  EXPECT_TRUE(status.has_value()) << "the rig did not finish in 150 s";
  auto document = ReadJsonFile(summary);
  if (!document) {
    ADD_FAILURE() << "no summary; the rig's output:\n" << Tail(launch.AllLines(), 6000);
    return nlohmann::json::object();
  }
  nlohmann::json result = *document;
  result["machine_stall_max_ms"] = witness.WorstMs();
  result["machine_stall_per_cpu_ms"] = witness.WorstPerCpuMs();
  result["machine_steal_ms"] = witness.StealMs();
  result["run_dir"] = run_dir;
  std::printf("%s summary: %s\n", name.c_str(), result.dump().c_str());
  return result;
}

// RunRig until a run has no steady-state deadline miss or the machine kept time through it (its
// stalls stayed under a quarter of the 20 ms deadline), at most three runs; the last one is
// returned.
nlohmann::json RunSteadyRig(const std::string& scenario, const std::string& domain,
                            const std::string& name, int busy_processes = 0) {
  constexpr double kMachineStallMs = 20.0 / 4;  // a quarter of the streams' 20 ms deadline
  nlohmann::json s;
  for (int run = 1; run <= 3; ++run) {
    s = RunRig(scenario, domain, name, busy_processes);
    if (s.empty() || s["deadline_misses_steady_state"] == 0) return s;
    const double stall_ms = s["machine_stall_max_ms"].get<double>();
    if (stall_ms < kMachineStallMs) return s;  // the misses are the rig's own
    std::printf(
        "run %d: %s deadline miss(es) in steady state, but the machine itself stalled "
        "%.1f ms (the test's own timer thread was that late): run again\n",
        run, s["deadline_misses_steady_state"].dump().c_str(), stall_ms);
  }
  return s;
}

// Pulses of the contact cue in the band simulator's log (t_s,tactor,event,intensity,cause): the
// times at which every tactor came to be on at full intensity at once, which the zone feedback
// never does (it adds one tactor per 200 degrees, at 0.6 with a 0.2 s onset pulse).
std::vector<double> CuePulses(const std::string& tactor_log, std::size_t tactors = 3) {
  std::ifstream in(tactor_log);
  std::string line;
  std::getline(in, line);  // header
  std::vector<int> level(tactors, 0);
  std::vector<double> pulses;
  bool all_full = false;
  std::string group_time;
  auto close_group = [&] {
    const bool now = std::all_of(level.begin(), level.end(), [](int l) { return l == 255; });
    if (now && !all_full) pulses.push_back(std::stod(group_time));
    all_full = now;
  };
  while (std::getline(in, line)) {
    std::stringstream fields(line);
    std::string t, tactor, event, intensity;
    std::getline(fields, t, ',');
    std::getline(fields, tactor, ',');
    std::getline(fields, event, ',');
    std::getline(fields, intensity, ',');
    if (t != group_time && !group_time.empty()) close_group();
    group_time = t;
    const std::size_t k = static_cast<std::size_t>(std::stoi(tactor)) - 1;
    if (k < tactors) level[k] = std::stoi(intensity);
  }
  if (!group_time.empty()) close_group();
  return pulses;
}

// What a grasp of the paper's cylinder must show, idle or loaded.
void ExpectGrasp(const nlohmann::json& s) {
  EXPECT_EQ(s["calibration"], "accepted");
  EXPECT_EQ(s["contact_detected"], true);
  ASSERT_TRUE(s["contact_detection_delay_ms"].is_number());
  EXPECT_GE(s["contact_detection_delay_ms"].get<double>(), 0.0);
  EXPECT_LE(s["contact_detection_delay_ms"].get<double>(), 100.0);
  EXPECT_EQ(s["false_contacts"], 0);
  // The wearer feels the contact: the cue on the band within 50 ms of the detection, once.
  ASSERT_TRUE(s["contact_cue_latency_ms"].is_number()) << "no contact cue on the band";
  EXPECT_GE(s["contact_cue_latency_ms"].get<double>(), 0.0);
  EXPECT_LE(s["contact_cue_latency_ms"].get<double>(), 50.0);
  EXPECT_EQ(s["contact_cues"], 1) << "the cue was repeated (at the hold or the release?)";
  EXPECT_EQ(CuePulses(s["run_dir"].get<std::string>() + "/tactors.csv").size(), 3u)
      << "the band's log does not show the cue's three pulses";
  // The tentacle holds the object instead of crushing it: the user keeps contracting at full
  // strength after the contact, and the coiling current settles at the grip (350 mA) instead
  // of rising until maximum coiling.
  ASSERT_TRUE(s["grip_current_ma"].is_object()) << "no grip after the contact";
  ASSERT_TRUE(s["grip_current_ma"]["steady"].is_number()) << "the squeeze never stopped";
  EXPECT_NEAR(s["grip_current_ma"]["steady"].get<double>(), 350.0, 0.2 * 350.0);
  EXPECT_LT(s["grip_current_ma"]["max"].get<double>(), 1.5 * 350.0);
  EXPECT_EQ(s["servo_overloads"], 0);
  // Held on the object (met at 350 deg; 350 mA is ~73 deg of wrap on the rig's model), well
  // short of maximum coiling (600 deg). Zone 3 starts at 400 deg.
  EXPECT_GE(s["max_rotation_deg"].get<double>(), 400.0);
  EXPECT_LE(s["max_rotation_deg"].get<double>(), 500.0);
  EXPECT_EQ(s["zones_visited"], nlohmann::json({0, 1, 2, 3}));
  EXPECT_EQ(s["max_active_tactors"], 3);
  // Motion starts on threshold crossings only: one coil, one uncoil.
  EXPECT_EQ(s["response_latency_ms"]["trials"], 2);
  EXPECT_LT(s["response_latency_ms"]["max"].get<double>(), 20.0);
  // The idle target is 1 ms (deploy/bench-latency.sh), the loaded one 2 ms (bench-load.sh).
  EXPECT_LE(s["emg_to_bus_latency_ms"]["p99"].get<double>(), 2.0);
  // Steady state (after calibration): every stream met its deadline, nothing was lost.
  EXPECT_EQ(s["deadline_misses_steady_state"], 0)
      << s["misses_by_endpoint"].dump() << "; the machine stalled up to "
      << s["machine_stall_max_ms"] << " ms";
  EXPECT_EQ(s["samples_lost"], 0) << s["misses_by_endpoint"].dump();
}

// The run's recording, as the summary names it: every topic with its schema, the counts the
// recorder reports, nothing lost (the gaps in the file, which must be its own count) and nothing
// dropped by its queue, and the streams at their rates (docs/recording.md).
void ExpectRecording(const nlohmann::json& s) {
  ASSERT_TRUE(s["recording"].is_string()) << "the summary names no recording";
  const std::string path = s["recording"];
  const auto run_dir = std::filesystem::path(s["run_dir"].get<std::string>()).lexically_normal();
  EXPECT_EQ(path.rfind((run_dir / "sim_rig_grasp-").string(), 0), 0u) << path;
  const auto facts = ExpectGoodRecording(path, AllTopics(), /*closed=*/true);
  const auto count = [&](const std::string& key) {
    return facts.counts.count(key) ? std::stoull(facts.counts.at(key)) : ~0ull;
  };
  EXPECT_EQ(facts.sequence_gaps, count("lost")) << "the recorder's own count of what it lost";
  EXPECT_EQ(count("lost"), 0u) << "samples the recorder missed at the rig's full rate";
  EXPECT_EQ(count("dropped"), 0u) << "its queue dropped samples";
  EXPECT_EQ(facts.session.count("scenario") ? facts.session.at("scenario") : "", "sim_rig_grasp");
  std::printf("recording: %llu messages, %llu lost before reception (%.2f %%), %s\n",
              static_cast<unsigned long long>(count("messages")),
              static_cast<unsigned long long>(count("lost")),
              100.0 * static_cast<double>(count("lost")) /
                  static_cast<double>(count("messages") + count("lost")),
              path.c_str());
  // The 1 kHz streams, and motor_state (two servos at 500 Hz), over their own span: what was
  // recorded and what was lost make the publishers' rate.
  for (const std::string topic :
       {"tentacle/emg/raw", "tentacle/emg/envelope", "tentacle/control/activation",
        "tentacle/actuation/motor_state"}) {
    const std::uint64_t n = facts.messages.count(topic) ? facts.messages.at(topic) : 0;
    ASSERT_GT(n, 1000u) << topic;
    const std::uint64_t gaps = facts.gaps.count(topic) ? facts.gaps.at(topic) : 0;
    EXPECT_NEAR(static_cast<double>(n + gaps - 1) / facts.span_s.at(topic), 1000.0, 50.0) << topic;
  }
  EXPECT_GT(facts.messages.at("tentacle/detection/contact"), 0u) << "the contact is recorded";
}

// The analysis path on the run's own recording: tentacle-export writes the CSVs and
// deploy/plot-recording.py draws the session (docs/recording.md, "Export and analysis").
void ExpectExportAndPlot(const nlohmann::json& s) {
  ASSERT_TRUE(s["recording"].is_string());
  const std::string dir = s["run_dir"].get<std::string>() + "/analysis";
  const std::string png = dir + "/recording.png";
  ChildProcess exporter(BinPath("tentacle-export"),
                        {s["recording"].get<std::string>(), "--csv", dir}, {}, dir + ".export.log");
  ASSERT_EQ(exporter.Wait(std::chrono::seconds(120)), 0)
      << "tentacle-export: " << dir << ".export.log";
  for (const char* csv : {"tentacle_emg_envelope.csv", "tentacle_control_activation.csv",
                          "tentacle_actuation_motor_state.csv", "tentacle_detection_contact.csv",
                          "tentacle_kinematics_state.csv"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/" + csv)) << csv;
  }
  ChildProcess plot("/usr/bin/python3",
                    {std::string(TENTACLE_SOURCE_DIR) + "/deploy/plot-recording.py", dir, "-o", png,
                     "--title", "sim_rig_grasp"},
                    {}, dir + ".plot.log");
  ASSERT_EQ(plot.Wait(std::chrono::seconds(120)), 0) << "plot-recording.py: " << dir << ".plot.log";
  std::ifstream in(png, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GE(bytes.size(), 8u) << png;
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_GT(bytes.size(), 60000u) << "four panels of 30 s of signals, not an empty figure";
}

TEST(SimRig, GraspOfThePapersCylinder) {
  nlohmann::json s = RunSteadyRig("sim_rig_grasp.txtpb", "64", "grasp");
  ASSERT_FALSE(s.empty());
  ExpectGrasp(s);
  ExpectRecording(s);
  ExpectExportAndPlot(s);
}

TEST(SimRig, GraspHoldsWithABusyProcessBeside) {
  nlohmann::json s = RunSteadyRig("sim_rig_grasp.txtpb", "74", "grasp_loaded", 1);
  ASSERT_FALSE(s.empty());
  ExpectGrasp(s);
  ExpectRecording(s);  // the recorder keeps up on a busy machine too
}

TEST(SimRig, NoisyFreeCoilReportsNoContact) {
  nlohmann::json s = RunSteadyRig("sim_rig_free_coil_noisy.txtpb", "65", "free_coil");
  ASSERT_FALSE(s.empty());
  EXPECT_EQ(s["calibration"], "accepted");
  EXPECT_EQ(s["object_present"], false);
  EXPECT_EQ(s["contact_detected"], false);
  EXPECT_EQ(s["false_contacts"], 0);
  // Nothing touched, so nothing is felt and nothing limits the coil.
  EXPECT_EQ(s["contact_cues"], 0);
  EXPECT_TRUE(s["contact_cue_latency_ms"].is_null());
  EXPECT_TRUE(CuePulses(s["run_dir"].get<std::string>() + "/tactors.csv").empty());
  EXPECT_TRUE(s["grip_current_ma"].is_null());
  EXPECT_EQ(s["servo_overloads"], 0);
  // The stop at maximum coiling (600 deg) holds, with the servo's deceleration.
  EXPECT_GE(s["max_rotation_deg"].get<double>(), 590.0);
  EXPECT_LE(s["max_rotation_deg"].get<double>(), 612.0);
  EXPECT_EQ(s["deadline_misses_steady_state"], 0)
      << s["misses_by_endpoint"].dump() << "; the machine stalled up to "
      << s["machine_stall_max_ms"] << " ms";
  EXPECT_EQ(s["samples_lost"], 0) << s["misses_by_endpoint"].dump();
}

}  // namespace
}  // namespace tentacle::testing
