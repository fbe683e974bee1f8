// Shared by the simulator's process tests: start tentacle-sim-band in ::testing::TempDir() and
// wait for its ready line, and read its CSV log while it runs.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "process.h"

namespace tentacle::sim_band::testing {

struct CsvRow {
  double t_s = 0.0;
  int tactor = 0;
  std::string event;
  int intensity = -1;
  std::string cause;
};

struct Sim {
  std::unique_ptr<tentacle::testing::ChildProcess> process;
  std::string link;
  std::string log;
  nlohmann::json ready;
};

/// Starts the simulator with --link/--log named after `name` (and the pid, so parallel runs do
/// not meet) plus `args`; fails the test when no ready line comes within 10 s.
inline Sim StartSim(const std::string& name, const std::vector<std::string>& args = {}) {
  Sim sim;
  std::string dir = ::testing::TempDir();
  if (!dir.empty() && dir.back() == '/') dir.pop_back();
  const std::string base = dir + "/" + name + "_" + std::to_string(getpid());
  sim.link = base + "_link";
  sim.log = base + ".csv";
  std::vector<std::string> all = {"--link", sim.link, "--log", sim.log};
  all.insert(all.end(), args.begin(), args.end());
  sim.process = std::make_unique<tentacle::testing::ChildProcess>(
      tentacle::testing::BinPath("tentacle-sim-band"), all, std::vector<std::string>{},
      base + ".stderr");
  const auto line = sim.process->NextLine(std::chrono::seconds(10));
  if (!line) {
    ADD_FAILURE() << "tentacle-sim-band printed no ready line";
    return sim;
  }
  sim.ready = nlohmann::json::parse(*line, nullptr, false);
  EXPECT_NE(line->find("\"event\":\"ready\""), std::string::npos) << *line;
  return sim;
}

/// The complete rows of the CSV log (header checked), as far as they are written.
inline std::vector<CsvRow> ReadCsv(const std::string& path) {
  std::ifstream file(path);
  std::stringstream all;
  all << file.rdbuf();
  std::string text = all.str();
  text.erase(text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1);  // partial row
  std::stringstream lines(text);
  std::vector<CsvRow> rows;
  std::string line;
  if (!std::getline(lines, line)) return rows;
  EXPECT_EQ(line, "t_s,tactor,event,intensity,cause");
  while (std::getline(lines, line)) {
    std::stringstream fields(line);
    CsvRow row;
    std::string t, tactor, intensity;
    std::getline(fields, t, ',');
    std::getline(fields, tactor, ',');
    std::getline(fields, row.event, ',');
    std::getline(fields, intensity, ',');
    std::getline(fields, row.cause, ',');
    row.t_s = std::stod(t);
    row.tactor = std::stoi(tactor);
    row.intensity = std::stoi(intensity);
    rows.push_back(row);
  }
  return rows;
}

/// Polls the log until `done` holds for its rows or `timeout` passes; returns the last rows read.
inline std::vector<CsvRow> WaitForRows(const std::string& path,
                                       const std::function<bool(const std::vector<CsvRow>&)>& done,
                                       std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  std::vector<CsvRow> rows = ReadCsv(path);
  while (!done(rows) && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    rows = ReadCsv(path);
  }
  return rows;
}

inline double RealtimeNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace tentacle::sim_band::testing
