// Runs the real tentacle-detect binary as a process on what users give it: a log too short to
// arm the detector warns, every bad input fails with exit code 1 and a message naming the line,
// bad flags exit with 2, the defaults are the library's (the rig's), and --config reads the
// service's file with the flags over it. What the detector finds is in detect_tool_test.cc.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "detect_tool_test_util.h"

namespace tentacle::detect_tool_test {
namespace {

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

}  // namespace
}  // namespace tentacle::detect_tool_test
