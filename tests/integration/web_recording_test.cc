// tentacle-web --recording on the replay fixture (tests/data/replay_grasp.mcap, a cut of a rig
// run: the motor state and the velocity command through a contact), domain 91, watched in
// Debian's headless chromium (dashboard_check.cjs): the page gets at least 20 updates/s and new
// points on the velocity and both servos' current plots, the mirrored detector's slope and the
// recorded contact show, pause holds the position, the slider seeks, play goes on from there,
// and a bad control is refused with 400. The screenshot is build/web-recording.png.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "process.h"
#include "tentacle/textio/lines.h"
#include "web_check.h"

namespace tentacle::testing {
namespace {

std::string ReadText(const std::string& path) {
  std::string text, error;
  textio::ReadWholeFile(path, &text, &error);
  return text;
}

TEST(WebRecording, PlaysTheFixtureWithPauseSeekAndPlay) {
  const std::string dir = ::testing::TempDir() + "/web_recording_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const std::string log = dir + "/web.log";
  const std::string source = TENTACLE_SOURCE_DIR;
  ChildProcess web(BinPath("tentacle-web"),
                   {"--domain", "91", "--transport", "local", "--port", "0", "--recording",
                    source + "/tests/data/replay_grasp.mcap", "--detection-config",
                    source + "/deploy/sim-rig/detection.txtpb"},
                   {}, log);
  const std::string url = WaitForWebUrl([&] { return ReadText(log); }, std::chrono::seconds(20));
  ASSERT_FALSE(url.empty()) << ReadText(log);
  const std::string screenshot = std::string(TENTACLE_BINARY_DIR) + "/web-recording.png";
  const auto report = RunDashboardCheck(
      {"--url", url, "--seconds", "3", "--recording", "--plots", "velocity,motor1,motor2",
       "--series", "motor.1.slope,motor.1.threshold", "--screenshot", screenshot});
  std::printf("%s\n", report.dump().c_str());
  EXPECT_TRUE(report["failures"].empty()) << report["failures"].dump(2);
  EXPECT_GE(report.value("updates_per_s", 0.0), 20.0);
  // The fixture's contact, and the detector mirrored from deploy/sim-rig/detection.txtpb drawn.
  EXPECT_GE(report.value("contacts", 0), 1);
  EXPECT_GT(report["series_total"].value("motor.1.slope", 0), 0) << report["series_total"].dump();
  EXPECT_TRUE(std::filesystem::exists(screenshot));
  EXPECT_EQ(web.Stop(), 0) << ReadText(log);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tentacle::testing
