// tentacle-geometry as a user runs it: the design JSON, the CAD table, the shape, the drawing,
// and the error for an impossible design.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "process.h"

namespace tentacle::testing {
namespace {

struct ToolRun {
  int status;
  std::string out;
};

ToolRun RunTool(const std::vector<std::string>& args) {
  const std::string err = ::testing::TempDir() + "/geometry_tool_stderr.txt";
  std::remove(err.c_str());
  ChildProcess tool(BinPath("tentacle-geometry"), args, {}, err);
  auto status = tool.Wait(std::chrono::seconds(30));
  std::string out;
  for (const auto& line : tool.AllLines()) out += line + "\n";
  std::ifstream in(err);
  std::stringstream err_text;
  err_text << in.rdbuf();
  return {status.value_or(-1), out + err_text.str()};
}

TEST(GeometryTool, DesignJsonHasTheDocumentedFields) {
  ToolRun run = RunTool({"--json"});
  ASSERT_EQ(run.status, 0) << run.out;
  auto j = nlohmann::json::parse(run.out);
  for (const char* key : {"b", "scale_ratio", "taper_angle_deg", "segment_count", "total_length_mm",
                          "max_winding_turns", "pulley_radius_mm", "cable_offset_mm", "segments"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_NEAR(j["b"].get<double>(), 0.1764, 1e-4);
  EXPECT_EQ(j["segments"].size(), 24u);
  EXPECT_EQ(j["segments"][0]["index"], 1);
  EXPECT_TRUE(j["segments"][0].contains("length_mm"));
  EXPECT_TRUE(j["segments"][0].contains("width_mm"));
}

TEST(GeometryTool, OptionsOverrideTheDesign) {
  ToolRun run = RunTool({"--json", "--segments", "12", "--taper-deg", "15"});
  ASSERT_EQ(run.status, 0) << run.out;
  auto j = nlohmann::json::parse(run.out);
  EXPECT_EQ(j["segment_count"], 12);
  EXPECT_DOUBLE_EQ(j["taper_angle_deg"].get<double>(), 15.0);
  EXPECT_DOUBLE_EQ(j["max_winding_turns"].get<double>(), 1.0);
}

TEST(GeometryTool, CsvTableForCad) {
  ToolRun run = RunTool({"--csv"});
  ASSERT_EQ(run.status, 0);
  std::istringstream in(run.out);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("index,", 0), 0u);
  int rows = 0;
  for (std::string line; std::getline(in, line);) rows += !line.empty();
  EXPECT_EQ(rows, 24);
}

TEST(GeometryTool, ShapePointsBaseFirst) {
  ToolRun run = RunTool({"--shape", "--motor-deg", "600", "--points", "50", "--json"});
  ASSERT_EQ(run.status, 0) << run.out;
  auto j = nlohmann::json::parse(run.out);
  ASSERT_EQ(j["points"].size(), 50u);
  EXPECT_DOUBLE_EQ(j["points"][0][0].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["points"][0][1].get<double>(), 0.0);
  EXPECT_NEAR(j["total_turn_deg"].get<double>(), 720.0, 1e-6);
}

TEST(GeometryTool, SvgFileIsWritten) {
  const std::string path = ::testing::TempDir() + "/winding_test.svg";
  std::remove(path.c_str());
  ToolRun run = RunTool({"--svg", path, "--motor-deg", "0,200,400,600"});
  ASSERT_EQ(run.status, 0) << run.out;
  std::ifstream in(path);
  std::stringstream svg;
  svg << in.rdbuf();
  EXPECT_NE(svg.str().find("<svg"), std::string::npos);
  EXPECT_NE(svg.str().find("zone 3"), std::string::npos);
}

TEST(GeometryTool, ImpossibleDesignIsAClearError) {
  ToolRun run = RunTool({"--json", "--initial-radius-mm", "-2"});
  EXPECT_NE(run.status, 0);
  EXPECT_NE(run.out.find("initial_radius_mm"), std::string::npos) << run.out;
  run = RunTool({"--shape", "--motor-deg", "abc"});
  EXPECT_NE(run.status, 0);
  EXPECT_NE(run.out.find("--motor-deg"), std::string::npos) << run.out;
}

}  // namespace
}  // namespace tentacle::testing
