// Runs the real tentacle-emg binary, as a process, on the real recording in tests/data and on
// small files written here. On the recording: the three bursts the data's README describes are
// found by the burst rule of tentacle::emg::FindBursts (docs/emg.md), each onset at most 150 ms
// after the README's, nothing is reported in the low-level stretches between them, and the lag of
// the causal chain against a zero-phase reference is measured and printed. Also: the activation
// column, CSV input with a time column, and bad inputs and command lines (a clear error naming
// the line, exit code 1 or 2, and no output file left behind or changed).
#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "process.h"
#include "tentacle/dsp/filter_design.h"
#include "tentacle/emg/burst_finder.h"
#include "tentacle/emg/recording_reader.h"

namespace tentacle::emg {
namespace {

using std::chrono::milliseconds;
namespace fs = std::filesystem;

const std::string kRecording = std::string(TENTACLE_SOURCE_DIR) + "/tests/data/biosppy-emg_1.txt";

// From tests/data/README.md: onsets, ends and zero-phase 5 Hz envelope peaks of the bursts.
constexpr double kReadmeOnsetS[] = {1.46, 15.45, 25.6};
constexpr double kReadmeEndS[] = {1.86, 17.2, 26.7};
constexpr double kReadmePeak[] = {84.0, 124.0, 93.0};
constexpr double kMaxOnsetLagS = 0.150;
// Stretches of low-level activity that must not be reported as bursts.
constexpr double kQuietS[][2] = {{22.0, 24.0}, {35.0, 41.0}, {44.0, 46.0}};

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

Table ParseCsv(const std::vector<std::string>& lines) {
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

std::vector<std::string> ReadLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// The zero-phase reference the README's figures come from: 20-450 Hz band-pass run forwards and
// backwards, rectified, and a 5 Hz envelope run forwards and backwards (no lag by construction).
std::vector<double> ZeroPhaseEnvelope(const std::vector<double>& raw, double fs) {
  auto filtfilt = [](dsp::SosCascade cascade, std::vector<double> x) {
    for (double& v : x) v = cascade.Process(v);
    cascade.Reset();
    std::reverse(x.begin(), x.end());
    for (double& v : x) v = cascade.Process(v);
    std::reverse(x.begin(), x.end());
    return x;
  };
  double mean = 0.0;
  for (double v : raw) mean += v;
  mean /= static_cast<double>(raw.size());
  std::vector<double> x(raw.size());
  for (std::size_t i = 0; i < raw.size(); ++i) x[i] = raw[i] - mean;
  dsp::SosCascade band = dsp::DesignButterworthHighPass(4, 20.0, fs);
  band.Append(dsp::DesignButterworthLowPass(4, 450.0, fs));
  x = filtfilt(band, x);
  for (double& v : x) v = std::fabs(v);
  return filtfilt(dsp::DesignButterworthLowPass(2, 5.0, fs), x);
}

// Lag (s) in 0..max_lag_s maximising the correlation of `delayed` with `reference`.
double CrossCorrelationLag(const std::vector<double>& reference, const std::vector<double>& delayed,
                           double fs, double max_lag_s) {
  auto centred = [](const std::vector<double>& v) {
    double mean = 0.0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    std::vector<double> out(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i] - mean;
    return out;
  };
  const std::vector<double> a = centred(reference);
  const std::vector<double> b = centred(delayed);
  const auto max_lag = static_cast<std::size_t>(max_lag_s * fs);
  std::size_t best_lag = 0;
  double best = -1e300;
  for (std::size_t lag = 0; lag <= max_lag; ++lag) {
    double sum = 0.0;
    for (std::size_t i = 0; i + lag < b.size(); ++i) sum += a[i] * b[i + lag];
    if (sum > best) {
      best = sum;
      best_lag = lag;
    }
  }
  return static_cast<double>(best_lag) / fs;
}

double MaxIn(const std::vector<double>& v, double fs, double from_s, double to_s) {
  const auto from = static_cast<std::size_t>(from_s * fs);
  const auto to = std::min(v.size(), static_cast<std::size_t>(to_s * fs));
  return *std::max_element(v.begin() + static_cast<std::ptrdiff_t>(from),
                           v.begin() + static_cast<std::ptrdiff_t>(to));
}

TEST_F(EmgToolTest, FindsTheThreeBurstsOfTheRealRecordingWithinTheLagBudget) {
  constexpr double kFs = 1000.0;
  const Recording recording = ReadRecording(kRecording);
  const std::vector<double> reference_envelope = ZeroPhaseEnvelope(recording.samples, kFs);
  const BurstAnalysis reference = FindBursts(reference_envelope, kFs);
  ASSERT_EQ(reference.bursts.size(), 3u);

  for (const std::string& envelope : std::vector<std::string>{"rms", "lowpass"}) {
    SCOPED_TRACE("--envelope " + envelope);
    const std::string output = Path("real-" + envelope + ".csv");
    const ToolRun run = Tool(
        {"--input", kRecording, "--output", output, "--envelope", envelope, "--log-level", "warn"});
    ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
    const Table table = ParseCsv(ReadLines(output));
    ASSERT_EQ(table.header, "t_s,raw,filtered,envelope");
    ASSERT_EQ(table.columns.size(), 4u);
    ASSERT_EQ(table.columns[3].size(), 63880u);
    EXPECT_NEAR(table.columns[0][63879], 63.879, 1e-9);
    EXPECT_EQ(table.columns[1], recording.samples);
    const std::vector<double>& env = table.columns[3];

    const BurstAnalysis causal = FindBursts(env, kFs);
    std::printf("[%s] rest %.2f, peak %.1f, detection level %.1f, edge level %.1f\n",
                envelope.c_str(), causal.rest_level, causal.peak_level, causal.detection_level,
                causal.edge_level);
    ASSERT_EQ(causal.bursts.size(), 3u);
    for (std::size_t i = 0; i < 3; ++i) {
      const Burst& b = causal.bursts[i];
      const Burst& r = reference.bursts[i];
      const double lag_vs_readme_s = b.onset_s - kReadmeOnsetS[i];
      std::printf(
          "[%s] burst %zu: %.3f-%.3f s, peak %.1f at %.3f s | README onset %.2f s: %+.0f ms | "
          "zero-phase reference %.3f-%.3f s, peak %.1f: onset lag %+.0f ms\n",
          envelope.c_str(), i + 1, b.onset_s, b.offset_s, b.peak, b.peak_s, kReadmeOnsetS[i],
          1e3 * lag_vs_readme_s, r.onset_s, r.offset_s, r.peak, 1e3 * (b.onset_s - r.onset_s));
      EXPECT_LE(lag_vs_readme_s, kMaxOnsetLagS) << "burst " << i + 1;
      EXPECT_GE(lag_vs_readme_s, -0.05) << "burst " << i + 1 << " starts before the README's";
      EXPECT_NEAR(b.offset_s, kReadmeEndS[i], 0.3) << "burst " << i + 1;
      // Causal: never earlier than the zero-phase reference under the same rule.
      EXPECT_GE(b.onset_s, r.onset_s) << "burst " << i + 1;
    }
    for (const auto& quiet : kQuietS) {
      const double level = MaxIn(env, kFs, quiet[0], quiet[1]);
      std::printf(
          "[%s] low-level activity %.0f-%.0f s: max %.1f = %.0f %% of the peak above rest\n",
          envelope.c_str(), quiet[0], quiet[1], level,
          100.0 * (level - causal.rest_level) / (causal.peak_level - causal.rest_level));
      EXPECT_LT(level, causal.detection_level);
    }
    const double xcorr_lag_s = CrossCorrelationLag(reference_envelope, env, kFs, 0.3);
    std::printf(
        "[%s] lag of the causal envelope behind the zero-phase reference "
        "(cross-correlation peak): %.0f ms\n",
        envelope.c_str(), 1e3 * xcorr_lag_s);
    EXPECT_GT(xcorr_lag_s, 0.0);
    EXPECT_LT(xcorr_lag_s, 0.1);
    if (envelope == "lowpass") {
      // The README's peaks and rest are of a 5 Hz envelope of the rectified signal, as this is.
      for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_NEAR(causal.bursts[i].peak, kReadmePeak[i], 0.15 * kReadmePeak[i]);
      }
      EXPECT_NEAR(causal.rest_level, 5.0, 1.0);
    }
    // The third burst is two contractions with rest between them; without merging they show.
    BurstRule no_merge;
    no_merge.merge_gap_ms = 0.0;
    const BurstAnalysis split = FindBursts(env, kFs, no_merge);
    ASSERT_EQ(split.bursts.size(), 4u);
    EXPECT_GT(split.bursts[2].onset_s, 25.5);
    EXPECT_LT(split.bursts[2].offset_s, 26.0);
    EXPECT_GT(split.bursts[3].onset_s, 26.3);
    EXPECT_LT(split.bursts[3].offset_s, 26.9);
  }
}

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
}  // namespace tentacle::emg
