// Runs the real tentacle-detect binary as a process on CSV logs this test writes: a known contact
// must come out as one row (CSV) or one object (JSON) at the right time, the options must take
// effect, and every bad input must fail with a non-zero exit and a message naming the line.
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

// A 4 s log at 500 Hz: motion from 0.5 s, contact at 2.0 s (1 A/s), or a bump in the baseline
// that hides the contact from the plain rule. Columns deliberately out of order, plus an extra.
std::string ContactCsv(bool with_velocity, bool baseline_bump, double from_s = 0.0) {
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
    if (sample.t_s < from_s) continue;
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

TEST(DetectTool, OptionsTakeEffect) {
  const std::string bump = TempPath("bump.csv");
  WriteFile(bump, ContactCsv(true, true));
  // The paper's failure mode: the plain rule misses, --robust finds it.
  const Result plain = RunTool({"--input", bump});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_EQ(plain.out.size(), 1u) << "header only";
  const Result robust = RunTool({"--input", bump, "--robust"});
  ASSERT_EQ(robust.exit_code, 0) << robust.err;
  EXPECT_EQ(robust.out.size(), 2u);
  // A huge k hides the contact.
  const std::string clean = TempPath("clean.csv");
  WriteFile(clean, ContactCsv(true, false));
  const Result strict = RunTool({"--input", clean, "--k", "1000"});
  ASSERT_EQ(strict.exit_code, 0) << strict.err;
  EXPECT_EQ(strict.out.size(), 1u);
  // More consecutive samples: found later.
  const Result first = RunTool({"--input", clean});
  const Result later =
      RunTool({"--input", clean, "--consecutive", "20", "--baseline-s=0.3", "--cutoff-hz", "12"});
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
  const Result cutoff = RunTool({"--input", path, "--cutoff-hz", "300"});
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
                           "--robust", "--cutoff-hz", "--rate"}) {
    EXPECT_NE(usage.find(flag), std::string::npos) << flag;
  }
  std::remove(path.c_str());
}

}  // namespace
