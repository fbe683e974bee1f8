// tentacle-experiment response, short (domain 93): three trials in each configuration on the
// whole sim rig, one run after the other. The report has the structure docs/experiments.md
// gives and its figures are in range: the envelope's rise from the onset tens of ms, the goal on
// the bus within a few ms of the crossing (300 ms later in the flick mode), the shaft moving
// within tens of ms of the goal, and the whole the sum of its parts. Bad command lines exit 2.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "json_file.h"
#include "process.h"

namespace tentacle::testing {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(Experiment, ResponseShortRunWritesTheReport) {
  const std::string out = ::testing::TempDir() + "/experiment_" + std::to_string(getpid());
  std::filesystem::remove_all(out);
  ChildProcess tool(BinPath("tentacle-experiment"),
                    {"response", "--trials", "3", "--seed", "4", "--domain", "93", "--output", out},
                    {}, out + ".stderr");
  const auto status = tool.Wait(std::chrono::seconds(400));
  ASSERT_TRUE(status.has_value()) << "did not finish";
  ASSERT_EQ(*status, 0) << Slurp(out + ".stderr");

  const auto document = ReadJsonFile(out + "/report.json");
  ASSERT_TRUE(document.has_value());
  const nlohmann::json& response = (*document)["response"];
  ASSERT_TRUE(response["conditions"]["machine"]["cpus"].is_number());
  EXPECT_EQ(response["paper"]["mean_ms"], 77.0);
  const auto& configurations = response["configurations"];
  ASSERT_EQ(configurations.size(), 3u);
  const char* names[] = {"one_channel_biceps", "one_channel_flick", "two_channel"};
  for (std::size_t i = 0; i < 3; ++i) {
    const nlohmann::json& c = configurations[i];
    SCOPED_TRACE(names[i]);
    EXPECT_EQ(c["name"], names[i]);
    EXPECT_EQ(c["rig"]["calibration"], "accepted");
    ASSERT_EQ(c["trials"].size(), 3u);
    EXPECT_EQ(c["complete"], 3) << c["trials"].dump();
    for (const char* interval : {"onset_to_threshold", "threshold_to_bus", "bus_to_motion",
                                 "threshold_to_motion", "onset_to_bus", "onset_to_motion"}) {
      EXPECT_EQ(c["intervals"][interval]["n"], 3) << interval;
    }
    for (const nlohmann::json& t : c["trials"]) {
      if (!t["complete"].get<bool>()) continue;
      const double rise = t["onset_to_threshold_ms"], bus = t["threshold_to_bus_ms"],
                   motion = t["bus_to_motion_ms"], whole = t["onset_to_motion_ms"];
      EXPECT_GT(rise, 10.0);
      EXPECT_LT(rise, 400.0);
      if (c["name"] == "one_channel_flick") {
        EXPECT_GT(bus, 295.0);  // the flick window
        EXPECT_LT(bus, 320.0);
      } else {
        EXPECT_GE(bus, 0.0);
        EXPECT_LT(bus, 5.0);
      }
      EXPECT_GT(motion, 2.0);
      EXPECT_LT(motion, 80.0);
      EXPECT_NEAR(whole, rise + bus + motion, 1e-6);
      EXPECT_NEAR(t["threshold_to_motion_ms"].get<double>(), bus + motion, 1e-6);
    }
    EXPECT_TRUE(std::filesystem::exists(out + "/figures/response_" + std::string(names[i]) +
                                        ".svg"));
    EXPECT_EQ(Slurp(out + "/figures/response_" + std::string(names[i]) + ".svg").rfind("<svg", 0),
              0u);
  }
  const std::string md = Slurp(out + "/report.md");
  EXPECT_NE(md.find("## Response time"), std::string::npos);
  EXPECT_NE(md.find("| interval | ours: mean ± SD |"), std::string::npos);
  EXPECT_NE(md.find("77 ± 19"), std::string::npos);
  EXPECT_NE(md.find("figures/response_two_channel.svg"), std::string::npos);
  std::filesystem::remove_all(out);
}

TEST(Experiment, BadCommandLinesExit2) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"sideways"}, std::vector<std::string>{},
        std::vector<std::string>{"response", "--trials", "0"},
        std::vector<std::string>{"response", "--busy", "99"}}) {
    ChildProcess tool(BinPath("tentacle-experiment"), args, {}, "/dev/null");
    EXPECT_EQ(tool.Wait(std::chrono::seconds(10)).value_or(-1), 2);
  }
}

}  // namespace
}  // namespace tentacle::testing
