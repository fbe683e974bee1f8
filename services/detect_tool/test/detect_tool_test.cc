// Runs the real tentacle-detect binary as a process on CSV logs this test writes: a known contact
// must come out as one row (CSV) or one object (JSON) at the right time and as the library finds
// it, a log without velocity is one motion, the options must take effect, and rows must be
// placed by their t_s. Inputs, flags and config files are in detect_tool_input_test.cc.
#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "detect_tool_test_util.h"
#include "tentacle/detection/motor_log.h"

namespace tentacle::detect_tool_test {
namespace {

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
}  // namespace tentacle::detect_tool_test
