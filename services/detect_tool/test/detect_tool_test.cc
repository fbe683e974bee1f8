// Runs the real tentacle-detect binary as a process on CSV logs this test writes: a known contact
// must come out as one row (CSV) or one object (JSON) at the right time, the defaults must be the
// library's (the rig's), --config must read the service's file with the flags over it, rows
// must be placed by their t_s, the options must take effect, and every bad input must fail with
// a non-zero exit and a message naming the line.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "process.h"
#include "synthetic_current.h"
#include "tentacle/detection/motor_log.h"

namespace {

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

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "detect_tool_test_" + std::to_string(getpid()) + "_" + name;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  ASSERT_TRUE(out.flush()) << path;
}

Result RunTool(const std::vector<std::string>& args) {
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
std::string ContactCsv(bool with_velocity, bool baseline_bump, double from_s = 0.0,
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

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  for (std::string field; std::getline(in, field, ',');) fields.push_back(field);
  return fields;
}

TEST(DetectTool, FindsTheContactInACsvLog) {
  const std::string path = TempPath("contact.csv");
  WriteFile(path, ContactCsv(true, false));
  const Result r = RunTool({"--input", path});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(r.out.size(), 2u) << r.err;
  EXPECT_EQ(r.out[0], "t_s,slope,threshold");
  const auto fields = SplitCsv(r.out[1]);
  ASSERT_EQ(fields.size(), 3u) << r.out[1];
  const double t_s = std::stod(fields[0]);
  EXPECT_GT(t_s, kContactS);
  EXPECT_LT(t_s, kContactS + kPaperDelayS);
  EXPECT_GT(std::stod(fields[1]), std::stod(fields[2])) << "slope must exceed the threshold";

  // The same answer as the library on the same file.
  const auto expected = tentacle::detection::DetectInLog(
      tentacle::detection::ReadMotorLogCsv(path), tentacle::detection::ContactDetectorConfig{});
  ASSERT_EQ(expected.size(), 1u);
  EXPECT_NEAR(t_s, expected[0].t_s, 1e-6);
  std::remove(path.c_str());
}

TEST(DetectTool, JsonToAFileIncludesTheBaselineStatistics) {
  const std::string path = TempPath("json.csv");
  const std::string out_path = TempPath("out.json");
  WriteFile(path, ContactCsv(true, false));
  const Result r = RunTool({"--input", path, "--json", "--output", out_path});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.out.empty()) << "with --output nothing goes to stdout";
  const auto json = nlohmann::json::parse(ReadAll(out_path));
  ASSERT_TRUE(json.is_array());
  ASSERT_EQ(json.size(), 1u) << json.dump();
  const auto& d = json[0];
  for (const char* key : {"t_s", "slope", "threshold", "mean", "std"}) {
    EXPECT_TRUE(d.contains(key) && d[key].is_number()) << key << " in " << d.dump();
  }
  EXPECT_GT(d["t_s"].get<double>(), kContactS);
  EXPECT_LT(d["t_s"].get<double>(), kContactS + kPaperDelayS);
  EXPECT_NEAR(d["threshold"].get<double>(), d["mean"].get<double>() + 4.0 * d["std"].get<double>(),
              1e-6);
  std::remove(path.c_str());
  std::remove(out_path.c_str());
}

TEST(DetectTool, WithoutVelocityTheLogIsOneMotion) {
  const std::string path = TempPath("novel.csv");
  WriteFile(path, ContactCsv(false, false, 0.5));  // the log begins at the motion start
  const Result r = RunTool({"--input", path, "--rate", "500"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(r.out.size(), 2u) << r.err;
  const double t_s = std::stod(SplitCsv(r.out[1])[0]);
  EXPECT_GT(t_s, kContactS);
  EXPECT_LT(t_s, kContactS + kPaperDelayS);
  std::remove(path.c_str());
}

// The paper's rule on the logs' 500 Hz: the settings the figures of these tests were made with.
const std::vector<std::string> kPaper500 = {"--paper-rule", "--rate", "500"};

std::vector<std::string> With(std::vector<std::string> args, const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

TEST(DetectTool, OptionsTakeEffect) {
  const std::string bump = TempPath("bump.csv");
  WriteFile(bump, ContactCsv(true, true));
  // The paper's failure mode: the plain rule misses, --robust finds it.
  const Result plain = RunTool(With({"--input", bump}, kPaper500));
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_EQ(plain.out.size(), 1u) << "header only";
  const Result robust = RunTool(With({"--input", bump, "--robust"}, kPaper500));
  ASSERT_EQ(robust.exit_code, 0) << robust.err;
  EXPECT_EQ(robust.out.size(), 2u);
  // A huge k hides the contact.
  const std::string clean = TempPath("clean.csv");
  WriteFile(clean, ContactCsv(true, false));
  const Result strict = RunTool({"--input", clean, "--k", "1000"});
  ASSERT_EQ(strict.exit_code, 0) << strict.err;
  EXPECT_EQ(strict.out.size(), 1u);
  // More consecutive samples: found later.
  const Result first = RunTool(With({"--input", clean}, kPaper500));
  const Result later = RunTool(
      With({"--input", clean, "--consecutive", "20", "--baseline-s=0.3", "--cutoff-hz", "12"},
           kPaper500));
  ASSERT_EQ(first.out.size(), 2u);
  ASSERT_EQ(later.out.size(), 2u) << later.err;
  EXPECT_GT(std::stod(SplitCsv(later.out[1])[0]), std::stod(SplitCsv(first.out[1])[0]));
  std::remove(bump.c_str());
  std::remove(clean.c_str());
}

TEST(DetectTool, WarnsWhenTheLogNeverArmsTheDetector) {
  const std::string path = TempPath("short.csv");
  WriteFile(path, "t_s,current_ma\n0,60\n0.002,61\n0.004,60\n");
  const Result r = RunTool({"--input", path});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, std::vector<std::string>{"t_s,slope,threshold"});
  EXPECT_NE(r.err.find("never armed"), std::string::npos) << r.err;
  std::remove(path.c_str());
}

TEST(DetectTool, BadInputFailsNamingTheLine) {
  struct Case {
    const char* name;
    std::string text;
    std::string expected;  // after "<path>:"
  };
  const std::string good_head = "t_s,current_ma,velocity\n0,60,1\n0.002,61,1\n";
  const Case cases[] = {
      {"nan", good_head + "0.004,nan,1\n", "4: current_ma is NaN"},
      {"text", good_head + "0.004,61,1\n0.006,sixty,1\n", "5: current_ma 'sixty' is not a number"},
      {"column", "t_s,velocity\n0,1\n", "1: the header has no 'current_ma' column"},
      {"time", good_head + "0.002,62,1\n", "4: t_s 0.002 does not increase"},
      {"format", "t_s;current_ma\n0;60\n", "1: unknown format"},
      {"fields", good_head + "0.004,62\n", "4: 2 fields, but the header has 3"},
      {"empty", "", "1: no CSV header"},
      {"header_only", "t_s,current_ma\n", "1: no data rows"},
  };
  for (const Case& test : cases) {
    const std::string path = TempPath(std::string(test.name) + ".csv");
    WriteFile(path, test.text);
    const Result r = RunTool({"--input", path});
    EXPECT_EQ(r.exit_code, 1) << test.name << ": " << r.err;
    EXPECT_NE(r.err.find(path + ":" + test.expected), std::string::npos)
        << test.name << ": stderr was '" << r.err << "'";
    EXPECT_TRUE(r.out.empty()) << test.name;
    std::remove(path.c_str());
  }
  const std::string missing = TempPath("does_not_exist.csv");
  const Result r = RunTool({"--input", missing});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find(missing + ": cannot be opened"), std::string::npos) << r.err;
}

TEST(DetectTool, BadFlagsAreRejected) {
  const std::string path = TempPath("flags.csv");
  WriteFile(path, ContactCsv(true, false));
  const Result k = RunTool({"--input", path, "--k", "0"});
  EXPECT_EQ(k.exit_code, 2);
  EXPECT_NE(k.err.find("(--k): k: 0 must be"), std::string::npos) << k.err;
  const Result cutoff = RunTool({"--input", path, "--cutoff-hz", "600"});  // 1 kHz grid
  EXPECT_EQ(cutoff.exit_code, 2);
  EXPECT_NE(cutoff.err.find("Nyquist"), std::string::npos) << cutoff.err;
  const Result nan = RunTool({"--input", path, "--baseline-s", "nan"});
  EXPECT_EQ(nan.exit_code, 2);
  EXPECT_NE(nan.err.find("--baseline-s"), std::string::npos) << nan.err;
  const Result unknown = RunTool({"--input", path, "--bogus"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("unknown flag '--bogus'"), std::string::npos) << unknown.err;
  const Result no_input = RunTool({});
  EXPECT_EQ(no_input.exit_code, 2);
  EXPECT_NE(no_input.err.find("--input is required"), std::string::npos) << no_input.err;
  const Result help = RunTool({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  std::string usage;
  for (const auto& line : help.out) usage += line + "\n";
  for (const char* flag : {"--input", "--output", "--json", "--k", "--consecutive", "--baseline-s",
                           "--robust", "--cutoff-hz", "--rate", "--config", "--paper-rule",
                           "--max-gap-s", "--no-compensate-motion"}) {
    EXPECT_NE(usage.find(flag), std::string::npos) << flag;
  }
  EXPECT_NE(usage.find("0: 1 / the median t_s interval"), std::string::npos) << usage;
  EXPECT_NE(usage.find("(default: 500)"), std::string::npos) << "the grid rate's default";
  const Result both = RunTool({"--input", path, "--compensate-motion", "--no-compensate-motion"});
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.err.find("exclude each other"), std::string::npos) << both.err;
  std::remove(path.c_str());
}

TEST(DetectTool, TheRigsConfigFileGivesTheDefaults) {
  // One source of defaults: the service's shipped file names nothing the library does not
  // already default to, so replaying with it is replaying without it.
  const std::string rig = std::string(TENTACLE_SOURCE_DIR) + "/deploy/sim-rig/detection.txtpb";
  const std::string path = TempPath("rig.csv");
  WriteFile(path, ContactCsv(true, false));
  const Result defaults = RunTool({"--input", path, "--json"});
  const Result with_file = RunTool({"--input", path, "--json", "--config", rig});
  ASSERT_EQ(defaults.exit_code, 0) << defaults.err;
  ASSERT_EQ(with_file.exit_code, 0) << with_file.err;
  EXPECT_EQ(with_file.out, defaults.out);
  std::string text;
  for (const auto& line : with_file.out) text += line + "\n";
  const auto json = nlohmann::json::parse(text);
  ASSERT_EQ(json.size(), 1u);
  EXPECT_GT(json[0]["t_s"].get<double>(), kContactS);
  EXPECT_LT(json[0]["t_s"].get<double>(), kContactS + kPaperDelayS);
  std::remove(path.c_str());
}

TEST(DetectTool, ConfigFileSetsTheDetectorAndFlagsOverrideIt) {
  const std::string bump = TempPath("config_bump.csv");
  WriteFile(bump, ContactCsv(true, true));
  const std::string paper = TempPath("paper.txtpb");
  WriteFile(paper,
            "# the paper's rule at 500 Hz, as a lab's detection.txtpb would say it\n"
            "motor_ids: 1\n"
            "detector { sample_rate_hz: 500 cutoff_hz: 15 settle_s: 0.2 baseline_s: 0.5 k: 4 "
            "motion_compensation: false }\n");
  // The file's plain rule misses on the bump, exactly as --paper-rule --rate 500 does ...
  const Result from_file = RunTool({"--input", bump, "--config", paper});
  ASSERT_EQ(from_file.exit_code, 0) << from_file.err;
  EXPECT_EQ(from_file.out.size(), 1u) << "header only";
  // ... a flag on top of the file changes it (--robust finds the contact) ...
  const Result robust = RunTool({"--input", bump, "--config", paper, "--robust"});
  ASSERT_EQ(robust.exit_code, 0) << robust.err;
  ASSERT_EQ(robust.out.size(), 2u) << robust.err;
  // ... and a flag beats the file's own value (k: 4 in the file, 1000 on the line).
  const Result strict = RunTool({"--input", bump, "--config", paper, "--robust", "--k", "1000"});
  ASSERT_EQ(strict.exit_code, 0) << strict.err;
  EXPECT_EQ(strict.out.size(), 1u);
  const Result preset = RunTool(With({"--input", bump, "--robust"}, kPaper500));
  EXPECT_EQ(preset.out, robust.out) << "the file and the preset are the same rule";

  // A bad file is a settings error naming the file and the field.
  const std::string bad = TempPath("bad.txtpb");
  WriteFile(bad, "detector { cutoff_hz: -3 }\n");
  const Result invalid = RunTool({"--input", bump, "--config", bad});
  EXPECT_EQ(invalid.exit_code, 2);
  EXPECT_NE(invalid.err.find(bad + ": detector.cutoff_hz: -3"), std::string::npos) << invalid.err;
  WriteFile(bad, "detector { bogus: 1 }\n");
  const Result unknown = RunTool({"--input", bump, "--config", bad});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find(bad), std::string::npos) << unknown.err;
  EXPECT_NE(unknown.err.find("bogus"), std::string::npos) << unknown.err;
  const Result missing = RunTool({"--input", bump, "--config", TempPath("none.txtpb")});
  EXPECT_EQ(missing.exit_code, 2);
  for (const std::string& file : {bump, paper, bad}) std::remove(file.c_str());
}

TEST(DetectTool, RowsArePlacedByTheirTimes) {
  // Gaps of 10-30 ms in the log, in both rules' baselines and at the start of the contact's rise:
  // handled by time, with a warning that says so, and the contact found where the gapless log
  // has it.
  auto skip = [](double t_s) {
    return (t_s > 1.30 && t_s < 1.32) || (t_s > 1.61 && t_s < 1.64) || (t_s > 2.002 && t_s < 2.012);
  };
  const std::string gappy = TempPath("gappy.csv");
  const std::string clean = TempPath("gapless.csv");
  WriteFile(gappy, ContactCsv(true, false, 0.0, skip));
  WriteFile(clean, ContactCsv(true, false));
  for (const auto& rule : {std::vector<std::string>{}, kPaper500}) {
    const Result with_gaps = RunTool(With({"--input", gappy, "--log-level", "info"}, rule));
    const Result without = RunTool(With({"--input", clean}, rule));
    ASSERT_EQ(with_gaps.exit_code, 0) << with_gaps.err;
    ASSERT_EQ(with_gaps.out.size(), 2u) << with_gaps.err;
    ASSERT_EQ(without.out.size(), 2u) << without.err;
    EXPECT_NE(with_gaps.err.find("handled by time"), std::string::npos) << with_gaps.err;
    const double t_gaps = std::stod(SplitCsv(with_gaps.out[1])[0]);
    const double t_clean = std::stod(SplitCsv(without.out[1])[0]);
    // Within two 2 ms samples: the gap in the rise lies within the low-pass's memory of the
    // detection (irregular_sampling_test.cc measures the same).
    EXPECT_NEAR(t_gaps, t_clean, 0.004 + 1e-6) << (rule.empty() ? "defaults" : "paper rule");
    std::printf("%s: detection %.3f s with gaps, %.3f s without\n",
                rule.empty() ? "defaults" : "paper rule", t_gaps, t_clean);
    // The library on the same file agrees to the row.
    tentacle::detection::ContactDetectorConfig config;
    if (!rule.empty()) {
      config = tentacle::detection::PaperRule();
      config.sample_rate_hz = 500.0;
    }
    const auto expected =
        tentacle::detection::DetectInLog(tentacle::detection::ReadMotorLogCsv(gappy), config);
    ASSERT_EQ(expected.size(), 1u);
    EXPECT_NEAR(t_gaps, expected[0].t_s, 1e-6);
  }
  // --rate 0 takes the grid rate from the median interval (500 Hz here) even when --rate was
  // given before it; without --rate the grid is the default (the rig's 500 Hz).
  const Result derived =
      RunTool({"--input", gappy, "--rate", "250", "--rate", "0", "--log-level", "info"});
  ASSERT_EQ(derived.exit_code, 0) << derived.err;
  EXPECT_NE(derived.err.find("on a 500.000 Hz grid"), std::string::npos) << derived.err;
  const Result explicit_rate = RunTool({"--input", gappy, "--rate", "1000", "--log-level", "info"});
  EXPECT_NE(explicit_rate.err.find("on a 1000.000 Hz grid"), std::string::npos)
      << explicit_rate.err;
  const Result nominal = RunTool({"--input", gappy, "--log-level", "info"});
  EXPECT_NE(nominal.err.find("on a 500.000 Hz grid"), std::string::npos) << nominal.err;
  std::remove(gappy.c_str());
  std::remove(clean.c_str());
}

}  // namespace
