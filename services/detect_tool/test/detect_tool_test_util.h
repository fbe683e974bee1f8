// Shared by the two halves of detect_tool_test (what the detector finds; inputs, flags and
// config files): tentacle-detect run as a process with its stdout, stderr and exit code
// collected, per-process temporary files, and the synthetic 500 Hz contact log both halves feed
// it.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "process.h"
#include "synthetic_current.h"

namespace tentacle::detect_tool_test {

namespace synthetic = tentacle::detection::synthetic;
using tentacle::testing::BinPath;
using tentacle::testing::ChildProcess;

constexpr double kContactS = 2.0;
constexpr double kPaperDelayS = 0.128;

struct Result {
  int exit_code = -1;
  std::vector<std::string> out;  // stdout lines
  std::string err;               // all of stderr
};

inline std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "detect_tool_test_" + std::to_string(getpid()) + "_" + name;
}

inline std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

inline void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  ASSERT_TRUE(out.flush()) << path;
}

inline Result RunTool(const std::vector<std::string>& args) {
  const std::string err_path = TempPath("stderr.txt");
  std::remove(err_path.c_str());
  Result result;
  {
    ChildProcess child(BinPath("tentacle-detect"), args, {}, err_path);
    const auto code = child.Wait(std::chrono::seconds(60));
    EXPECT_TRUE(code.has_value()) << "tentacle-detect did not finish in 60 s";
    result.exit_code = code.value_or(-1);
    while (child.NextLine(std::chrono::seconds(5))) {
    }
    result.out = child.AllLines();
  }
  result.err = ReadAll(err_path);
  std::remove(err_path.c_str());
  return result;
}

// A 4 s log at 500 Hz: motion from 0.5 s, contact at 2.0 s (1 A/s), or a bump in the paper
// rule's baseline that hides the contact from it. Columns deliberately out of order, plus an
// extra. `skip` drops rows (gaps in the log's time).
inline std::string ContactCsv(bool with_velocity, bool baseline_bump, double from_s = 0.0,
                              bool (*skip)(double t_s) = nullptr) {
  synthetic::Scenario s;
  s.seed = 123;
  s.current_ma = [baseline_bump](double t) {
    const double bump_ma = baseline_bump && t >= 0.9 && t < 0.93 ? 40.0 : 0.0;
    return synthetic::MotionCurrentMa(t, 0.5) + bump_ma +
           synthetic::ContactRiseMa(t, kContactS, 1000.0, 500.0);
  };
  s.velocity_rad_s = [](double t) { return synthetic::Window(t, 0.5, 1e9, 1.0); };
  std::ostringstream csv;
  csv.precision(10);
  csv << (with_velocity ? "position,current_ma,velocity,t_s\n" : "current_ma,t_s\n");
  int position = 0;
  for (const auto& sample : synthetic::Render(s)) {
    if (sample.t_s < from_s || (skip != nullptr && skip(sample.t_s))) continue;
    if (with_velocity) csv << position++ << ',';
    csv << sample.current_ma << ',';
    if (with_velocity) csv << sample.velocity_rad_s << ',';
    csv << sample.t_s << '\n';
  }
  return csv.str();
}

// The paper's rule on the logs' 500 Hz: the settings the figures of these tests were made with.
inline const std::vector<std::string> kPaper500 = {"--paper-rule", "--rate", "500"};

inline std::vector<std::string> With(std::vector<std::string> args,
                                     const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

}  // namespace tentacle::detect_tool_test
