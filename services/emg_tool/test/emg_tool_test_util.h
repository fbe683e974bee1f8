// Shared by the two halves of emg_tool_test (the real recording's bursts; calibration, CSV
// input and bad inputs): the fixture that runs tentacle-emg as a process in its own temporary
// directory and collects its exit code, stdout and stderr, and the parser of the CSV it writes.
#pragma once

#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "process.h"

namespace tentacle::emg::emg_tool_test {

using std::chrono::milliseconds;
namespace fs = std::filesystem;

inline const std::string kRecording =
    std::string(TENTACLE_SOURCE_DIR) + "/tests/data/biosppy-emg_1.txt";

struct ToolRun {
  int exit_code = -1;
  std::vector<std::string> stdout_lines;
  std::string stderr_text;
};

class EmgToolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "tentacle-emg-test-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    dir_ = pattern;
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  std::string Write(const std::string& name, const std::string& text) const {
    std::ofstream(Path(name), std::ios::binary) << text;
    return Path(name);
  }

  ToolRun Tool(const std::vector<std::string>& args) {
    const std::string stderr_path = Path("stderr-" + std::to_string(runs_++) + ".txt");
    ToolRun run;
    {
      testing::ChildProcess child(testing::BinPath("tentacle-emg"), args, {}, stderr_path);
      const auto code = child.Wait(milliseconds(60000));
      EXPECT_TRUE(code.has_value()) << "tentacle-emg did not finish";
      run.exit_code = code.value_or(-1);
      while (child.NextLine(milliseconds(5000))) {
      }
      run.stdout_lines = child.AllLines();
    }
    std::ifstream in(stderr_path);
    std::stringstream text;
    text << in.rdbuf();
    run.stderr_text = text.str();
    fs::remove(stderr_path);
    return run;
  }

  fs::path dir_;
  int runs_ = 0;
};

struct Table {
  std::string header;
  std::vector<std::vector<double>> columns;  // columns[c][row]
};

inline Table ParseCsv(const std::vector<std::string>& lines) {
  Table table;
  if (lines.empty()) return table;
  table.header = lines[0];
  const auto width =
      static_cast<std::size_t>(std::count(lines[0].begin(), lines[0].end(), ',') + 1);
  table.columns.resize(width);
  for (std::size_t i = 1; i < lines.size(); ++i) {
    std::stringstream row(lines[i]);
    std::string field;
    for (std::size_t c = 0; c < width && std::getline(row, field, ','); ++c) {
      table.columns[c].push_back(std::stod(field));
    }
  }
  return table;
}

inline std::vector<std::string> ReadLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

}  // namespace tentacle::emg::emg_tool_test
