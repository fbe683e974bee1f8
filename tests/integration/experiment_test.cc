// tentacle-experiment, short (domain 93): `response` with two trials in the flick and the
// two-channel configurations (the paper's one-channel one differs from the two-channel one only
// in the velocity law's mode, which control's tests cover) on the whole sim rig, one run after
// the other, then `zones` with three trials into the same report.
// The report has the structure docs/experiments.md gives and its figures are in range: the
// envelope's rise from the onset tens of ms, the goal on the bus within a few ms of the crossing
// (300 ms later in the flick mode), the shaft moving within tens of ms of the goal, the whole the
// sum of its parts; every zone trial identified, each border's tactor starting within 50 ms.
// Then `tentaclectl study zones` runs the human protocol against the zone run's recording
// (tentacle-replay of its motor state), with the operator's answers on its stdin: its CSV has the
// recording's zones as the reference and marks the answers. Bad command lines exit 2.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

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
                    {"response", "--trials", "2", "--seed", "4", "--domain", "93", "--output", out,
                     "--configurations", "one_channel_flick,two_channel"},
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
  ASSERT_EQ(configurations.size(), 2u);
  const char* names[] = {"one_channel_flick", "two_channel"};
  for (std::size_t i = 0; i < 2; ++i) {
    const nlohmann::json& c = configurations[i];
    SCOPED_TRACE(names[i]);
    EXPECT_EQ(c["name"], names[i]);
    EXPECT_EQ(c["rig"]["calibration"], "accepted");
    ASSERT_EQ(c["trials"].size(), 2u);
    EXPECT_EQ(c["complete"], 2) << c["trials"].dump();
    for (const char* interval : {"onset_to_threshold", "threshold_to_bus", "bus_to_motion",
                                 "threshold_to_motion", "onset_to_bus", "onset_to_motion"}) {
      EXPECT_EQ(c["intervals"][interval]["n"], 2) << interval;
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
    EXPECT_TRUE(
        std::filesystem::exists(out + "/figures/response_" + std::string(names[i]) + ".svg"));
    EXPECT_EQ(Slurp(out + "/figures/response_" + std::string(names[i]) + ".svg").rfind("<svg", 0),
              0u);
  }
  // The zones, into the same report.
  ChildProcess zones(BinPath("tentacle-experiment"),
                     {"zones", "--trials", "3", "--seed", "4", "--domain", "93", "--output", out},
                     {}, out + ".zones.stderr");
  const auto zones_status = zones.Wait(std::chrono::seconds(300));
  ASSERT_TRUE(zones_status.has_value()) << "zones did not finish";
  ASSERT_EQ(*zones_status, 0) << Slurp(out + ".zones.stderr");
  const auto both = ReadJsonFile(out + "/report.json");
  ASSERT_TRUE(both.has_value());
  EXPECT_TRUE((*both).contains("response")) << "the response section was lost";
  const nlohmann::json& z = (*both)["zones"];
  ASSERT_EQ(z["trials"].size(), 3u);
  EXPECT_EQ(z["complete"], 3) << z["trials"].dump();
  EXPECT_EQ(z["correct"], 3) << z["trials"].dump();
  EXPECT_EQ(z["onsets"], z["zones_entered"]) << "a tactor started twice, or not at all";
  EXPECT_GE(z["latency_ms"]["all"]["n"].get<int>(), 3);
  EXPECT_GE(z["latency_ms"]["all"]["min"].get<double>(), -1.0);
  EXPECT_LE(z["latency_ms"]["all"]["max"].get<double>(), 50.0);
  EXPECT_TRUE(std::filesystem::exists(out + "/runs/zones/reference.csv"));
  EXPECT_TRUE(std::filesystem::exists(out + "/figures/zones.svg"));

  const std::string md = Slurp(out + "/report.md");
  EXPECT_NE(md.find("## Response time"), std::string::npos);
  EXPECT_NE(md.find("## Zone feedback"), std::string::npos);
  EXPECT_NE(md.find("| interval | ours: mean ± SD |"), std::string::npos);
  EXPECT_NE(md.find("77 ± 19"), std::string::npos);
  EXPECT_NE(md.find("figures/response_two_channel.svg"), std::string::npos);

  // The human protocol against the zone run's recording: answers right, wrong, right.
  std::vector<int> actual;
  for (const auto& t : z["trials"]) actual.push_back(t["actual_zone"]);
  const auto wrong = [](int zone) { return zone == 1 ? 2 : 1; };
  const std::string answers = std::to_string(actual[0]) + "\\n" + std::to_string(wrong(actual[1])) +
                              "\\n" + std::to_string(actual[2]) + "\\n";
  const std::string csv = out + "/study.csv";
  ChildProcess study("/bin/sh",
                     {"-c", "printf '" + answers + "' | '" + BinPath("tentaclectl") +
                                "' study zones --participant T1 --trials 3 --seed 4 --domain 93 "
                                "--log-level warn --output '" +
                                csv + "'"},
                     {}, out + ".study.stderr");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ChildProcess replay(
      BinPath("tentacle-replay"),
      {z["rig"]["recording"].get<std::string>(), "--topics", "tentacle/actuation/motor_state",
       "--start", "12", "--domain", "93", "--log-level", "warn"},
      {}, out + ".replay.stderr");
  const auto study_status = study.Wait(std::chrono::seconds(120));
  ASSERT_TRUE(study_status.has_value()) << "the study did not finish";
  EXPECT_EQ(*study_status, 0) << Slurp(out + ".study.stderr");
  std::ifstream rows(csv);
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line,
            "participant,trial,target_zone,actual_zone,stop_rotation_deg,answer,correct,"
            "stopped_at_utc");
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(std::getline(rows, line)) << "trial " << i + 1 << " missing";
    std::vector<std::string> f;
    std::stringstream fields(line);
    for (std::string cell; std::getline(fields, cell, ',');) f.push_back(cell);
    ASSERT_GE(f.size(), 7u) << line;
    EXPECT_EQ(f[0], "T1");
    EXPECT_EQ(f[1], std::to_string(i + 1));
    EXPECT_EQ(f[2], std::to_string(z["trials"][i]["target_zone"].get<int>()));
    EXPECT_EQ(f[3], std::to_string(actual[i])) << "the study's reference is not the recording's";
    EXPECT_EQ(f[6], i == 1 ? "0" : "1") << line;
  }
  std::filesystem::remove_all(out);
}

TEST(Experiment, BadCommandLinesExit2) {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"sideways"}, std::vector<std::string>{},
        std::vector<std::string>{"response", "--trials", "0"},
        std::vector<std::string>{"response", "--busy", "99"},
        std::vector<std::string>{"response", "--configurations", "sideways"}}) {
    ChildProcess tool(BinPath("tentacle-experiment"), args, {}, "/dev/null");
    EXPECT_EQ(tool.Wait(std::chrono::seconds(10)).value_or(-1), 2);
  }
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"study"}, std::vector<std::string>{"study", "zones"},
        std::vector<std::string>{"study", "zones", "--participant", "a,b"},
        std::vector<std::string>{"study", "zones", "--participant", "P1", "--trials", "0"}}) {
    ChildProcess tool(BinPath("tentaclectl"), args, {}, "/dev/null");
    EXPECT_EQ(tool.Wait(std::chrono::seconds(10)).value_or(-1), 2) << args.size();
  }
}

}  // namespace
}  // namespace tentacle::testing
