// Every shipped manifest parses, names existing executables and expands its variables
// (tentacle-launch --list), and the three-host one splits the services over the three hosts.
#include <gtest/gtest.h>

#include "process.h"

namespace tentacle::testing {
namespace {

std::vector<std::string> List(const std::string& manifest, const std::string& host) {
  std::vector<std::string> args = {std::string(TENTACLE_SOURCE_DIR) + "/deploy/" + manifest,
                                   "--list", "--log-level", "warn"};
  if (!host.empty()) args.insert(args.end(), {"--host", host});
  ChildProcess launch(BinPath("tentacle-launch"), args);
  auto status = launch.Wait(std::chrono::seconds(20));
  EXPECT_EQ(status.value_or(-1), 0) << manifest;
  return launch.AllLines();
}

TEST(Manifests, SimRigListsEveryService) {
  auto lines = List("sim-rig/manifest.txtpb", "");
  EXPECT_EQ(lines.size(), 12u);
  std::string all;
  for (const auto& l : lines) all += l + "\n";
  for (const char* name :
       {"sim-emg:", "sim-dxl:", "sim-band:", "record:", "sensing:", "control:", "actuation:",
        "detection:", "haptics:", "web:", "monitor:", "session:"}) {
    EXPECT_NE(all.find(name), std::string::npos) << name;
  }
  EXPECT_EQ(all.find("${"), std::string::npos) << "unexpanded variable:\n" << all;
  // The recorder writes build/recordings/<scenario>-<UTC time>.mcap, and the session names the
  // same file in its summary.
  auto argument_after = [&](const std::string& service, const std::string& flag) {
    for (const auto& line : lines) {
      if (line.rfind(service + ":", 0) != 0) continue;
      const auto at = line.find(" " + flag + " ");
      if (at == std::string::npos) return std::string();
      const auto begin = at + flag.size() + 2;
      return line.substr(begin, line.find(' ', begin) - begin);
    }
    return std::string();
  };
  const std::string recording = argument_after("record", "--output");
  EXPECT_NE(recording.find("/bin/../recordings/sim_rig_grasp-2"), std::string::npos) << recording;
  EXPECT_EQ(recording.size() - recording.rfind('-'), std::string("-20261218T000000Z.mcap").size())
      << recording;
  EXPECT_EQ(argument_after("session", "--recording"), recording);
}

TEST(Manifests, ThreeHostSplitsTheServices) {
  EXPECT_EQ(List("three-host/manifest.txtpb", "board").size(), 1u);
  EXPECT_EQ(List("three-host/manifest.txtpb", "band").size(), 1u);
  EXPECT_EQ(List("three-host/manifest.txtpb", "desktop").size(), 4u);
  EXPECT_EQ(List("transport-demo/manifest.txtpb", "").size(), 3u);
}

TEST(Manifests, ThreeHostSimulatedKeepsEachDeviceWithItsDriver) {
  auto joined = [](const std::vector<std::string>& lines) {
    std::string all;
    for (const auto& l : lines) all += l + "\n";
    return all;
  };
  const std::string board = joined(List("three-host/sim-manifest.txtpb", "board"));
  const std::string band = joined(List("three-host/sim-manifest.txtpb", "band"));
  const std::string desktop = joined(List("three-host/sim-manifest.txtpb", "desktop"));
  for (const char* name : {"sim-emg:", "sensing:"}) EXPECT_NE(board.find(name), std::string::npos);
  for (const char* name : {"sim-band:", "haptics:"}) EXPECT_NE(band.find(name), std::string::npos);
  for (const char* name :
       {"sim-dxl:", "actuation:", "control:", "detection:", "monitor:", "session:"}) {
    EXPECT_NE(desktop.find(name), std::string::npos) << name;
  }
  EXPECT_EQ(List("three-host/sim-manifest.txtpb", "").size(), 10u);
  EXPECT_EQ((board + band + desktop).find("${"), std::string::npos);
}

}  // namespace
}  // namespace tentacle::testing
