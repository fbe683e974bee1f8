// Shared by the two halves of sim_emg_test (the synthetic stream; replay and a simulator that
// stops, is killed or ends): tentacle-sim-emg started on a pty link in a per-process temp dir,
// the test scenario, and frames read through the real BoardReader with their arrival times.
#pragma once

#include <gtest/gtest.h>
#include <time.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "process.h"
#include "tentacle/board/board_reader.h"
#include "tentacle/board/frame.h"

namespace tentacle::board::sim_emg_test {

using tentacle::testing::BinPath;
using tentacle::testing::ChildProcess;
using Clock = std::chrono::steady_clock;

// Per process: builds in other directories may run this test at the same time.
inline std::string TempPath(const std::string& name) {
  static const std::string dir = [] {
    std::string base = ::testing::TempDir();
    if (!base.empty() && base.back() == '/') base.pop_back();
    const std::string d = base + "/sim_emg_test." + std::to_string(::getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir + "/" + name;
}

inline std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  std::ofstream(path) << text;
  return path;
}

inline std::int64_t RealNowNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// Rest 0.6 s, contraction at 0.7 for 0.6 s, rest: quiet apart from the EMG and a little noise.
inline const char* kScenario = R"(
  name: "sim-emg test" seed: 7
  emg { adc_bits: 12 dc_offset_counts: 2048 mvc_amplitude_counts: 300 rest_noise_counts: 2
        hum_amplitude_counts: 0 artefact_rate_per_s: 0 }
  phases { label: "rest" duration_s: 0.6 }
  phases { label: "contract" duration_s: 0.6 start_activation: 0.7 }
  phases { label: "relax" duration_s: 2 }
)";

struct Sim {
  std::unique_ptr<ChildProcess> process;
  nlohmann::json start;
};

// Starts the simulator and waits for its start line.
inline Sim StartSim(const std::string& tag, std::vector<std::string> args) {
  Sim sim;
  args.insert(args.begin(), {"--link", TempPath(tag + ".link"), "--log-level", "warn"});
  sim.process = std::make_unique<ChildProcess>(
      BinPath("tentacle-sim-emg"), args, std::vector<std::string>{}, TempPath(tag + ".stderr"));
  const auto line = sim.process->WaitForLine(
      [](const std::string& l) { return l.find("\"event\":\"start\"") != std::string::npos; },
      std::chrono::seconds(10));
  if (!line) {
    ADD_FAILURE() << "no start line from tentacle-sim-emg (" << tag << ")";
    return sim;
  }
  sim.start = nlohmann::json::parse(*line);
  return sim;
}

struct Received {
  Frame frame;
  std::int64_t arrival_real_ns;
};

// Reads until `until_seq` has arrived or `limit` passes.
inline std::vector<Received> ReadUntil(BoardReader& reader, std::uint32_t until_seq,
                                       std::chrono::milliseconds limit) {
  std::vector<Received> out;
  const auto give_up = Clock::now() + limit;
  Frame frame;
  while (Clock::now() < give_up) {
    if (!reader.Read(frame, std::chrono::milliseconds(20))) continue;
    out.push_back({frame, RealNowNs()});
    if (frame.header.seq >= until_seq) break;
  }
  return out;
}

}  // namespace tentacle::board::sim_emg_test
