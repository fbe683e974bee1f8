// Runs the real tentacle-emg binary, as a process, on small files written here: the activation
// column of a calibration profile, CSV input with a time column, and bad inputs and command lines
// (a clear error naming the line, exit code 1 or 2, and no output file left behind or changed).
// The bursts of the real recording are in emg_tool_test.cc.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "emg_tool_test_util.h"

namespace tentacle::emg::emg_tool_test {
namespace {

TEST_F(EmgToolTest, CalibrationAddsTheActivationColumn) {
  const std::string profile = Write("profile.txtpb",
                                    "user: \"test\"\nchannel: 0\nmethod: MVC\n"
                                    "rest_level: 5.8\nreference_level: 150\n"
                                    "reference_activation: 1\nsample_rate_hz: 1000\n");
  const std::string output = Path("activation.csv");
  const ToolRun run = Tool(
      {"--input", kRecording, "--output", output, "--calibration", profile, "--log-level", "warn"});
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  const Table table = ParseCsv(ReadLines(output));
  ASSERT_EQ(table.header, "t_s,raw,filtered,envelope,activation");
  ASSERT_EQ(table.columns.size(), 5u);
  std::size_t at_one = 0;
  std::size_t at_zero = 0;
  for (std::size_t i = 0; i < table.columns[3].size(); ++i) {
    const double expected = std::clamp((table.columns[3][i] - 5.8) / (150.0 - 5.8), 0.0, 1.0);
    ASSERT_NEAR(table.columns[4][i], expected, 2e-6) << "row " << i;  // the map is float
    if (table.columns[4][i] == 1.0) ++at_one;
    if (table.columns[4][i] == 0.0) ++at_zero;
  }
  EXPECT_GT(at_one, 0u);                            // the strongest burst exceeds the reference
  EXPECT_GT(at_zero, table.columns[3].size() / 3);  // rest is about half of the recording

  const std::string bad = Write("bad.txtpb", "rest_level: 50\nreference_level: 20\n");
  ToolRun rejected = Tool({"--input", kRecording, "--output", output, "--calibration", bad});
  EXPECT_EQ(rejected.exit_code, 1);
  EXPECT_NE(rejected.stderr_text.find("reference_level"), std::string::npos)
      << rejected.stderr_text;
  const std::string unknown = Write("unknown.txtpb", "rest_level: 5\nbogus_field: 1\n");
  rejected = Tool({"--input", kRecording, "--output", output, "--calibration", unknown});
  EXPECT_EQ(rejected.exit_code, 1);
  EXPECT_NE(rejected.stderr_text.find("unknown.txtpb:2"), std::string::npos)
      << rejected.stderr_text;
}

TEST_F(EmgToolTest, CsvWithTimeColumnToStdout) {
  // 2 s of a 100 Hz sinusoid of amplitude 100 at 2 kHz, with its own time column.
  std::ostringstream csv;
  csv << "time,emg\n";
  constexpr double kFs = 2000.0;
  for (int n = 0; n < 4000; ++n) {
    const double t = 10.0 + n / kFs;
    char line[64];
    std::snprintf(line, sizeof line, "%.4f,%.3f\n", t,
                  2048.0 + 100.0 * std::sin(2 * M_PI * 100 * n / kFs));
    csv << line;
  }
  const std::string input = Write("sine.csv", csv.str());
  const ToolRun run = Tool({"--input", input, "--log-level", "warn"});
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  const Table table = ParseCsv(run.stdout_lines);
  ASSERT_EQ(table.header, "t_s,raw,filtered,envelope");
  ASSERT_EQ(table.columns[0].size(), 4000u);
  EXPECT_DOUBLE_EQ(table.columns[0][0], 10.0);
  EXPECT_NEAR(table.columns[0][3999], 10.0 + 3999 / kFs, 1e-9);
  // The RMS of the sinusoid, so the chain ran at 2 kHz (at another rate the band-pass and the
  // 100 ms window would give another level).
  EXPECT_NEAR(table.columns[3].back(), 100.0 / std::sqrt(2.0), 0.5);

  // A single column needs --rate.
  const std::string single = Write("single.csv", "1\n2\n3\n4\n");
  EXPECT_EQ(Tool({"--input", single}).exit_code, 2);
  const ToolRun with_rate = Tool({"--input", single, "--rate", "1000", "--log-level", "warn"});
  EXPECT_EQ(with_rate.exit_code, 0) << with_rate.stderr_text;
  EXPECT_EQ(with_rate.stdout_lines.size(), 5u);
}

TEST_F(EmgToolTest, BadInputIsAnErrorNamingTheLineAndLeavesNoOutput) {
  struct Case {
    std::string name;
    std::string text;
    std::string expected;  // in stderr, after the file name
  };
  const std::vector<Case> cases = {
      {"letters.csv", "1\n2\nabc\n", ":3: value 'abc' is not a number"},
      {"nan.csv", "t,v\n0,1\n0.001,2\n0.002,NaN\n", ":4: field 2 (value) 'NaN' is not a finite"},
      {"columns.csv", "1\n2\n3,4\n", ":3: 2 fields, expected 1"},
      {"format.txt", "# EDF+ export\n1\n", ":1: unknown format"},
      {"empty.csv", "", ": empty file"},
      {"header.csv", "value\n", ": no samples"},
      {"gap.csv", "0,1\n0.001,2\n0.002,3\n0.009,4\n0.010,5\n", ":4: time step"},
      {"stf.txt", "# Simple Text Format\n# Sampling Rate (Hz):= 1000\n1\n2\nx\n", ":5: value 'x'"},
  };
  const std::string output = Path("out.csv");
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    Write("out.csv", "previous\n");
    const std::string input = Write(c.name, c.text);
    const ToolRun run = Tool({"--input", input, "--output", output, "--rate", "1000"});
    EXPECT_EQ(run.exit_code, 1);
    EXPECT_NE(run.stderr_text.find(input + c.expected), std::string::npos) << run.stderr_text;
    EXPECT_EQ(ReadLines(output), std::vector<std::string>{"previous"});
  }
  const ToolRun missing = Tool({"--input", Path("missing.csv"), "--output", Path("new.csv")});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.stderr_text.find("missing.csv: cannot open"), std::string::npos);
  EXPECT_FALSE(fs::exists(Path("new.csv")));
  // No temporary file is left either: only the inputs, out.csv and nothing else.
  for (const auto& entry : fs::directory_iterator(dir_)) {
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
  }
}

TEST_F(EmgToolTest, BadCommandLinesExitWithTwo) {
  const std::string output = Path("out.csv");
  struct Case {
    std::vector<std::string> args;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {{"--input", kRecording, "--bogus"}, "unknown flag '--bogus'"},
      {{"--output", output}, "--input is required"},
      {{"--input", kRecording, "--highpass-hz", "600"}, "highpass_hz = 600"},
      {{"--input", kRecording, "--lowpass-order", "0"}, "lowpass_order = 0"},
      {{"--input", kRecording, "--notch-hz", "nan"}, "--notch-hz: 'nan' is not a finite number"},
      {{"--input", kRecording, "--notch-hz", "700"}, "notch_hz = 700"},
      {{"--input", kRecording, "--envelope", "mav"}, "--envelope: 'mav'"},
      {{"--input", kRecording, "--format", "edf"}, "--format: 'edf'"},
      {{"--input", kRecording, "--rate", "2000"}, "contradicts the 1000 Hz"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = c.args;
    if (std::find(args.begin(), args.end(), "--output") == args.end()) {
      args.insert(args.end(), {"--output", output});
    }
    const ToolRun run = Tool(args);
    EXPECT_EQ(run.exit_code, 2) << c.expected;
    EXPECT_NE(run.stderr_text.find(c.expected), std::string::npos)
        << "expected '" << c.expected << "' in: " << run.stderr_text;
    EXPECT_FALSE(fs::exists(output)) << c.expected;
  }
  const ToolRun help = Tool({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  ASSERT_FALSE(help.stdout_lines.empty());
  EXPECT_EQ(help.stdout_lines[0].rfind("Usage: tentacle-emg", 0), 0u);
}

}  // namespace
}  // namespace tentacle::emg::emg_tool_test
