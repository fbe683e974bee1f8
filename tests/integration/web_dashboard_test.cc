// The live view on the whole simulated rig (domain 88, WEB_PORT=0), watched in Debian's headless
// chromium (dashboard_check.cjs, playwright-core) through the rig's grasp: every frame taken at
// once (at least 20/s: the server sends 25) and at least 5 redraws/s, the page sharing the two
// cores with the real-time rig; new points on every series (both EMG channels' raw signal and
// envelope, the activation, the intention, the velocity command, both servos' current, the
// detector's slope and threshold); the health table lists the five services alive; the contact
// is shown; and tentacle-haptics, killed (SIGKILL) mid-run, turns GONE on the page within
// a second. The launcher restarts it, as its manifest says. The screenshot is
// build/web-dashboard.png. A run whose rig itself fell behind is run once more (see the test).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <sstream>
#include <thread>

#include "json_file.h"
#include "process.h"
#include "tentacle/textio/lines.h"
#include "web_check.h"

namespace tentacle::testing {
namespace {

std::string Joined(const std::vector<std::string>& lines) {
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  return text;
}

// The pid of `parent`'s child whose command name is `comm` (15 characters at most), or 0.
pid_t ChildNamed(pid_t parent, const std::string& comm) {
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    const auto open = line.find('('), close = line.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 2));
    char state = 0;
    pid_t ppid = 0;
    rest >> state >> ppid;
    if (ppid == parent && line.substr(open + 1, close - open - 1) == comm) {
      return static_cast<pid_t>(std::stol(name));
    }
  }
  return 0;
}

std::int64_t UnixMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// One run of the rig with the page watching it; the check's report, and the rig's own summary in
// *summary (empty when it wrote none).
nlohmann::json RunOnce(int attempt, nlohmann::json* summary) {
  const std::string dir = ::testing::TempDir() + "/web_dashboard_" + std::to_string(getpid()) +
                          "_" + std::to_string(attempt);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  // The board's stream starts 3 s after the launch: the grasp's coil 13.5 s later.
  const auto t0_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                         std::chrono::system_clock::now().time_since_epoch())
                         .count() +
                     3'000'000'000LL;
  ChildProcess launch(BinPath("tentacle-launch"),
                      {std::string(TENTACLE_SOURCE_DIR) + "/deploy/sim-rig/manifest.txtpb",
                       "--domain", "88", "--run-dir", dir, "--summary-json", dir + "/summary.json",
                       "--start-at-ns", std::to_string(t0_ns)},
                      {"WEB_PORT=0", "RECORDINGS_DIR=" + dir}, dir + "/launch.stderr");
  const std::string url =
      WaitForWebUrl([&] { return Joined(launch.AllLines()); }, std::chrono::seconds(30));
  if (url.empty()) {
    ADD_FAILURE() << "no URL from tentacle-web: " << Joined(launch.AllLines());
    return nlohmann::json::object();
  }

  const std::string killed_file = dir + "/haptics-killed-at";
  const std::string screenshot = std::string(TENTACLE_BINARY_DIR) + "/web-dashboard.png";
  auto check = std::async(std::launch::async, [&] {
    // Every frame (25/s) taken at once; redraws as often as the machine allows beside a
    // real-time rig on its two cores: at least 5/s (docs/web.md has the figures). The grasp's
    // contact comes ~17.5 s after the launch, after the window when the browser starts quickly.
    return RunDashboardCheck({"--url",
                              url,
                              "--seconds",
                              "15",
                              "--min-redraws",
                              "5",
                              "--until-contact-s",
                              "30",
                              "--plots",
                              "emg0,emg1,activation,velocity,motor1,motor2",
                              "--series",
                              "emg.raw.0,emg.envelope.0,emg.raw.1,emg.envelope.1,activation.0,"
                              "intention,motor.1.current,motor.2.current",
                              "--processes",
                              "sensing,control,actuation,detection,haptics",
                              "--watch",
                              "haptics",
                              "--killed-file",
                              killed_file,
                              "--gone-within-ms",
                              "1000",
                              "--screenshot",
                              screenshot});
  });
  // Inside the check's window, before the coil.
  std::this_thread::sleep_for(std::chrono::seconds(9));
  const pid_t haptics = ChildNamed(launch.pid(), "tentacle-haptic");
  if (haptics <= 0 || ::kill(haptics, SIGKILL) != 0) {
    ADD_FAILURE() << "no tentacle-haptics under the launcher to kill";
  }
  std::ofstream(killed_file) << UnixMs() << "\n";
  nlohmann::json report = check.get();
  launch.Stop(std::chrono::seconds(15));
  *summary = ReadJsonFile(dir + "/summary.json").value_or(nlohmann::json::object());
  return report;
}

// The page is judged beside a healthy rig: when the check fails and the rig itself missed
// deadlines in steady state (the machine, not the page, fell behind: a fresh-clone CI run's rig
// had 929 misses and EMG->bus p50 1.0 ms instead of 0.2, its page 0.3 redraws/s), it runs once
// more, as sim_rig_test does after a stall of the machine.
TEST(WebDashboard, TheLiveRigOnThePageAndAKilledServiceTurnsGone) {
  nlohmann::json report, summary;
  for (int attempt = 1; attempt <= 2; ++attempt) {
    report = RunOnce(attempt, &summary);
    if (::testing::Test::HasFatalFailure()) return;
    const bool failed = !report.value("failures", nlohmann::json::array()).empty();
    const int misses = summary.value("deadline_misses_steady_state", 0);
    if (!failed || misses == 0 || attempt == 2) break;
    std::printf(
        "run %d: the page's check failed (%s) while the rig itself missed %d deadlines in "
        "steady state (EMG->bus p50 %.2f ms): the machine fell behind, run again\n",
        attempt, report["failures"].dump().c_str(), misses,
        summary.value("emg_to_bus_latency_ms", nlohmann::json::object()).value("p50", 0.0));
  }
  std::printf("%s\n", report.dump().c_str());
  EXPECT_TRUE(report["failures"].empty()) << report["failures"].dump(2);
  EXPECT_GE(report.value("frames_per_s", 0.0), 20.0);
  EXPECT_GE(report.value("updates_per_s", 0.0), 5.0);
  ASSERT_TRUE(report["gone_after_ms"].is_number()) << report.dump(2);
  EXPECT_LE(report["gone_after_ms"].get<double>(), 1000.0);
  EXPECT_EQ(report.value("watched_row", ""), "GONE");
  EXPECT_GE(report.value("contacts", 0), 1) << "the grasp's contact on the page";
  EXPECT_GT(report["series_total"].value("motor.1.slope", 0), 0) << "the detector's slope";
  EXPECT_GT(report["series_total"].value("motor.1.threshold", 0), 0);
  EXPECT_TRUE(std::filesystem::exists(std::string(TENTACLE_BINARY_DIR) + "/web-dashboard.png"));
}

}  // namespace
}  // namespace tentacle::testing
