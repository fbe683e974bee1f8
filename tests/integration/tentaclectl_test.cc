// The calibration flow with a person's command (domain 73): the simulated board (a user at rest,
// then contracting as hard as they can, then at rest again, each step taken when the test signals
// it, as a user follows the operator's prompts: --paced), tentacle-sensing and tentacle-control
// as processes, and `tentaclectl calibrate` as the operator would run it. Nothing depends on how
// fast the processes start: the user contracts when tentaclectl says "CONTRACT NOW". The first
// calibration guides rest and MVC with a countdown, is accepted and stored, and control uses it; a
// second one without a real contraction is rejected with its reason; `tentaclectl load` reports
// whether control now has a usable profile.
#include <gtest/gtest.h>

#include <signal.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "process.h"
#include "tentacle/transport/node.h"

namespace tentacle::testing {
namespace {

using std::chrono::milliseconds;

std::string Joined(ChildProcess& process) {
  std::string all;
  for (const auto& line : process.AllLines()) all += line + "\n";
  return all;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

TEST(Tentaclectl, CalibrateGuidesStoresRejectsAndLoads) {
  const std::string dir = ::testing::TempDir() + "/tentaclectl";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  {
    std::ofstream config(dir + "/control.txtpb");
    config << "profile_dir: \"" << dir << "/profiles\"\n";
  }
  const std::vector<std::string> domain = {"--domain", "73"};
  ChildProcess board(
      BinPath("tentacle-sim-emg"),
      {"--link", dir + "/emg", "--scenario",
       std::string(TENTACLE_SOURCE_DIR) + "/tests/integration/data/calibration_session.txtpb",
       "--paced"},
      {}, dir + "/sim-emg.stderr");
  ASSERT_TRUE(board.WaitForLine(
      [](const std::string& l) { return l.find("start_time_ns") != std::string::npos; },
      milliseconds(10000)));
  ChildProcess sensing(
      BinPath("tentacle-sensing"),
      {"--device", dir + "/emg", "--config",
       std::string(TENTACLE_SOURCE_DIR) + "/deploy/sim-rig/sensing.txtpb", "--domain", "73"},
      {}, dir + "/sensing.stderr");
  ChildProcess control(BinPath("tentacle-control"),
                       {"--config", dir + "/control.txtpb", "--domain", "73"}, {},
                       dir + "/control.stderr");

  // The user rests until tentaclectl says "CONTRACT NOW"; with `contract` they then contract
  // (the board's next phase), otherwise they go on resting.
  auto calibrate = [&](const std::string& user, const std::string& what, bool contract) {
    ChildProcess tool(BinPath("tentaclectl"),
                      {"calibrate", "--user", user, "--rest-s", "2.5", "--contraction-s", "3",
                       "--yes", "--domain", "73"},
                      {}, dir + "/" + user + ".stderr");
    const bool prompted =
        tool.WaitForLine(
                [](const std::string& l) { return l.find("CONTRACT NOW") != std::string::npos; },
                milliseconds(30000))
            .has_value();
    EXPECT_TRUE(prompted) << "tentaclectl never said CONTRACT NOW for " << user;
    if (prompted && contract) {
      EXPECT_TRUE(board.Signal(SIGUSR1));
    }
    const auto status = tool.Wait(milliseconds(30000));
    const std::string out = Joined(tool);
    std::printf("tentaclectl calibrate (%s):\n%s\n", what.c_str(), out.c_str());
    return std::make_pair(status.value_or(-1), out);
  };
  const auto [good_status, good_out] = calibrate("ada", "accepted", true);
  EXPECT_EQ(good_status, 0) << good_out;
  for (const char* text : {"1. Rest", "2. Then contract as hard as you can", "REST - relax",
                           "CONTRACT NOW", "Accepted: rest level"}) {
    EXPECT_NE(good_out.find(text), std::string::npos) << "missing '" << text << "'";
  }
  EXPECT_NE(good_out.find(" 3 2 1"), std::string::npos) << "no countdown";
  EXPECT_TRUE(std::filesystem::exists(dir + "/profiles/ada/channel0.txtpb"));

  // The user relaxes (the board's third phase). A second calibration (another user) at rest: no
  // contraction, rejected with the reason.
  EXPECT_TRUE(board.Signal(SIGUSR1));
  const auto [bad_status, bad_out] = calibrate("bob", "no contraction", false);
  EXPECT_EQ(bad_status, 1);
  EXPECT_NE(bad_out.find("Rejected: "), std::string::npos) << bad_out;
  EXPECT_FALSE(std::filesystem::exists(dir + "/profiles/bob/channel0.txtpb"));

  // Loading: the stored profile works, a user without one is refused with the reason.
  ChildProcess load(BinPath("tentaclectl"), {"load", "--user", "ada", "--domain", "73"}, {},
                    dir + "/load.stderr");
  EXPECT_EQ(load.Wait(milliseconds(20000)).value_or(-1), 0) << Joined(load);
  EXPECT_NE(Joined(load).find("uses the stored profiles of ada"), std::string::npos);
  ChildProcess none(BinPath("tentaclectl"), {"load", "--user", "nobody", "--domain", "73"}, {},
                    dir + "/none.stderr");
  EXPECT_EQ(none.Wait(milliseconds(20000)).value_or(-1), 1);
  std::ifstream none_err(dir + "/none.stderr");
  std::stringstream none_buffer;
  none_buffer << none_err.rdbuf();
  const std::string none_text = none_buffer.str();
  EXPECT_NE(none_text.find("no usable profile of nobody for channel 0"), std::string::npos)
      << none_text;

  // Control dies (SIGKILL) and is started again with the same config, which names no user: it
  // resumes the user last in use (ada; the refused load of nobody changed nothing) and its
  // activation is calibrated again without a calibration or a LOAD.
  ASSERT_TRUE(control.Signal(SIGKILL));
  control.Wait(milliseconds(5000));
  EXPECT_EQ(ReadFile(dir + "/profiles/active_user"), "ada\n");
  transport::NodeOptions options;
  options.name = "tentaclectl-test";
  options.domain_id = 73;
  options.publish_health = false;
  transport::Node node(options);
  std::atomic<bool> calibrated{false};
  auto activation = node.CreateReader<msg::Activation>(
      transport::topic::kActivation, [&](const msg::Activation& a, const transport::ReceiveInfo&) {
        if (a.calibrated()) calibrated = true;
      });
  ChildProcess restarted(BinPath("tentacle-control"),
                         {"--config", dir + "/control.txtpb", "--domain", "73"}, {},
                         dir + "/control-restarted.stderr");
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!calibrated && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(milliseconds(20));
  }
  EXPECT_TRUE(calibrated) << "the restarted control is not calibrated";
  const std::string log = ReadFile(dir + "/control-restarted.stderr");
  EXPECT_NE(log.find("resuming ada, the user last in use"), std::string::npos) << log;
  EXPECT_EQ(restarted.Stop(), 0);
  EXPECT_EQ(sensing.Stop(), 0);
}

}  // namespace
}  // namespace tentacle::testing
