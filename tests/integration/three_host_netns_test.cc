// The three-host rig for real (domain 68): the acquisition board, the tactor band and the desktop
// each get a network namespace of their own, linked by veth pairs to a bridge in a fourth
// namespace, with the addresses of deploy/three-host/*.xml (10.77.0.1/2/3, which exist only
// inside this test's namespaces). Each host runs `tentacle-launch
// deploy/three-host/sim-manifest.txtpb --host NAME` with its own Fast DDS profile (UDP on its own
// address, unicast discovery by initial peers, no multicast, no shared memory), all with one time
// zero. The scripted session on the desktop calibrates and grasps the paper's cylinder across the
// hosts, then coils again; during that coil the test cuts the board's link at the bridge. The
// desktop must then report the missed deadlines and the lost liveliness of sensing, and the
// motors must stop within one command deadline and stay stopped.
//
// It runs twice. Once unsecured (SECURITY empty) with a busy process beside the hosts. Once
// secured, as deploy/three-host does by default (docs/security.md): a folder of `tentaclectl
// security init` is given to every host as SECURITY, and during the calibration, with the motors
// at rest, an unauthenticated participant on the band's network (the attacker of tests/security,
// with the band's own network profile) publishes coil commands for 4 s: it must discover no
// Tentacle topic and match no reader, and the motor log must show the motors never moved while
// it did.
//
// Needs root (CAP_NET_ADMIN) and iproute2; without them the test says why and is skipped.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "json_file.h"
#include "monitor_stream.h"
#include "process.h"

namespace tentacle::testing {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;

constexpr const char* kDomain = "68";
// The scenario's second coil runs from 29 s to 37 s after the time zero; the cut falls 2 s in.
constexpr double kCutAtS = 31.0;
constexpr double kScenarioS = 38.5;

std::int64_t RealtimeNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string FindIp() {
  for (const char* path : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (access(path, X_OK) == 0) return path;
  }
  return "";
}

// Runs `ip ARGS...` to the end; returns its exit status and what it printed (stdout, then
// stderr, which names the reason of a failure).
struct IpResult {
  int status = -1;
  std::string output;
};

IpResult Ip(const std::string& ip, const std::vector<std::string>& args, const std::string& log) {
  ChildProcess child(ip, args, {}, log);
  IpResult result;
  result.status = child.Wait(milliseconds(10000)).value_or(-1);
  for (const auto& line : child.AllLines()) result.output += line + "\n";  // stdout
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  result.output += text.str();  // stderr
  return result;
}

// The four namespaces and their links; deleted again on destruction (which also removes the
// veth pairs and the bridge inside them).
class Hosts {
 public:
  Hosts(std::string ip, std::string dir)
      : ip_(std::move(ip)), dir_(std::move(dir)), prefix_("tnt" + std::to_string(getpid()) + "-") {}
  ~Hosts() {
    for (const auto& ns : created_) Ip(ip_, {"netns", "del", ns}, dir_ + "/ip-del.log");
  }

  std::string Ns(const std::string& host) const { return prefix_ + host; }

  // Deletes the namespaces an earlier run of this test left behind when it was killed (ctest's
  // timeout sends SIGKILL, so no destructor ran): tnt<pid>-* whose process is gone.
  void SweepStale() {
    const IpResult list = Ip(ip_, {"netns", "list"}, dir_ + "/ip-list.log");
    std::istringstream lines(list.output);
    std::string line;
    while (std::getline(lines, line)) {
      const std::string name = line.substr(0, line.find(' '));
      if (name.rfind("tnt", 0) != 0 || name.find('-') == std::string::npos) continue;
      const std::string pid = name.substr(3, name.find('-') - 3);
      if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
      if (std::filesystem::exists("/proc/" + pid)) continue;
      Ip(ip_, {"netns", "del", name}, dir_ + "/ip-del.log");
    }
  }

  // Creates everything; returns the first failure, or "" when the hosts are up.
  std::string Create() {
    for (const std::string host : {"sw", "board", "band", "desktop"}) {
      if (auto why = Run({"netns", "add", Ns(host)}); !why.empty()) return why;
      created_.push_back(Ns(host));
    }
    const std::string sw = Ns("sw");
    for (const auto& step :
         std::vector<std::vector<std::string>>{{"-n", sw, "link", "add", "br0", "type", "bridge"},
                                               {"-n", sw, "link", "set", "br0", "up"}}) {
      if (auto why = Run(step); !why.empty()) return why;
    }
    const std::vector<std::pair<std::string, std::string>> hosts = {
        {"board", "10.77.0.1"}, {"band", "10.77.0.2"}, {"desktop", "10.77.0.3"}};
    for (const auto& [host, address] : hosts) {
      const std::string port = host + "0";  // the host's port on the bridge
      for (const auto& step : std::vector<std::vector<std::string>>{
               {"-n", sw, "link", "add", port, "type", "veth", "peer", "name", "eth0", "netns",
                Ns(host)},
               {"-n", sw, "link", "set", port, "master", "br0"},
               {"-n", sw, "link", "set", port, "up"},
               {"-n", Ns(host), "addr", "add", address + "/24", "dev", "eth0"},
               {"-n", Ns(host), "link", "set", "eth0", "up"},
               {"-n", Ns(host), "link", "set", "lo", "up"}}) {
        if (auto why = Run(step); !why.empty()) return why;
      }
    }
    return "";
  }

  // Unplugs a host's cable at the bridge.
  std::string Cut(const std::string& host) {
    return Run({"-n", Ns("sw"), "link", "set", host + "0", "down"});
  }

 private:
  std::string Run(const std::vector<std::string>& args) {
    IpResult r = Ip(ip_, args, dir_ + "/ip.log");
    if (r.status == 0) return "";
    std::string command = "ip";
    for (const auto& a : args) command += " " + a;
    return command + " failed (status " + std::to_string(r.status) + "): " + r.output;
  }

  std::string ip_, dir_, prefix_;
  std::vector<std::string> created_;
};

struct MotorRow {
  double t_s = 0, velocity = 0, rotation_deg = 0;
  int stop_reason = 0;
};

std::vector<MotorRow> ReadMotorCsv(const std::string& path) {
  std::vector<MotorRow> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // t_s,current_ma,velocity,rotation_deg,stop_reason
  while (std::getline(in, line)) {
    MotorRow row;
    double current = 0;
    if (std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%d", &row.t_s, &current, &row.velocity,
                    &row.rotation_deg, &row.stop_reason) == 5) {
      rows.push_back(row);
    }
  }
  return rows;
}

// One run of the three hosts: `secured` with a folder of `tentaclectl security init` (and the
// stranger on the band's network during the calibration), else with SECURITY empty (unsecured);
// `hogs` busy processes beside them.
void RunThreeHosts(const std::string& tag, bool secured, int hogs_beside) {
  const std::string ip = FindIp();
  if (ip.empty()) GTEST_SKIP() << "iproute2 ('ip') is not installed: no network namespaces";
  if (geteuid() != 0) {
    GTEST_SKIP() << "creating network namespaces needs root (CAP_NET_ADMIN); running as uid "
                 << geteuid();
  }
  const std::string dir = ::testing::TempDir() + "/three_host_netns_" + tag;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Hosts hosts(ip, dir);
  hosts.SweepStale();
  if (std::string why = hosts.Create(); !why.empty()) {
    // Only a refusal by the system is a reason to skip; anything else is a failure.
    if (why.find("Operation not permitted") != std::string::npos ||
        why.find("Permission denied") != std::string::npos) {
      GTEST_SKIP() << "network namespaces cannot be made here: " << why;
    }
    FAIL() << "setting up the namespaces failed: " << why;
  }

  const auto hogs = StartBusyProcesses(hogs_beside, 300);
  const std::string source = TENTACLE_SOURCE_DIR;
  const std::string manifest = source + "/deploy/three-host/sim-manifest.txtpb";
  const std::string scenario = source + "/deploy/scenarios/three_host_grasp_and_coil.txtpb";
  const std::int64_t t0_ns = RealtimeNs() + 12'000'000'000;
  auto in_host = [&](const std::string& host, std::vector<std::string> args) {
    std::vector<std::string> all = {"netns", "exec", hosts.Ns(host)};
    all.insert(all.end(), args.begin(), args.end());
    return all;
  };
  auto launch_args = [&](const std::string& host, const std::string& profile) {
    std::vector<std::string> args = {BinPath("tentacle-launch"),
                                     manifest,
                                     "--host",
                                     host,
                                     "--domain",
                                     kDomain,
                                     "--qos-profiles",
                                     source + "/deploy/three-host/" + profile,
                                     "--start-at-ns",
                                     std::to_string(t0_ns),
                                     "--run-dir",
                                     dir + "/" + host};
    if (host == "desktop") args.insert(args.end(), {"--summary-json", dir + "/summary.json"});
    return in_host(host, args);
  };
  const std::string security = secured ? dir + "/security" : "";
  if (secured) {
    ChildProcess init(BinPath("tentaclectl"),
                      {"security", "init", security, "--manifest", manifest});
    ASSERT_EQ(init.Wait(std::chrono::seconds(60)).value_or(-1), 0) << "security init failed";
  }
  const std::vector<std::string> env = {"SCENARIO=" + scenario, "SECURITY=" + security};
  ChildProcess board(ip, launch_args("board", "board.xml"), env, dir + "/board.stderr");
  ChildProcess band(ip, launch_args("band", "band.xml"), env, dir + "/band.stderr");
  ChildProcess desktop(ip, launch_args("desktop", "desktop.xml"), env, dir + "/desktop.stderr");
  std::vector<std::string> monitor_args = {BinPath("tentacle-monitor"),
                                           "--domain",
                                           kDomain,
                                           "--json",
                                           "--interval-ms",
                                           "100",
                                           "--log-level",
                                           "warn",
                                           "--qos-profiles",
                                           source + "/deploy/three-host/desktop.xml"};
  if (secured) monitor_args.insert(monitor_args.end(), {"--security", security});
  MonitorStream monitor(ip, in_host("desktop", monitor_args));

  // All five services seen from the desktop, across the namespaces.
  auto all_up = monitor.WaitFor(
      [](const json& s) {
        for (const char* p : {"sensing", "haptics", "control", "actuation", "detection"}) {
          const json* entry = FindProcess(s, p);
          if (entry == nullptr || (*entry)["state"] != "alive") return false;
        }
        return true;
      },
      milliseconds(40000));
  ASSERT_TRUE(all_up.has_value()) << "the desktop never saw the services of all three hosts";

  // The stranger on the band's network, during the calibration (the motors at rest).
  constexpr double kIntruderFromS = 0.5, kIntruderForS = 4.0;
  while (RealtimeNs() < t0_ns + static_cast<std::int64_t>(kIntruderFromS * 1e9)) {
    std::this_thread::sleep_for(milliseconds(20));
  }
  nlohmann::json intruder = {{"writer", true}, {"matched_readers", 0}, {"topics", json::array()}};
  if (secured) {
    ChildProcess stranger(ip,
                          in_host("band", {BinPath("tentacle-test-intruder"), "--domain", kDomain,
                                           "--qos-profiles", source + "/deploy/three-host/band.xml",
                                           "--seconds", std::to_string(kIntruderForS)}),
                          {}, dir + "/intruder.stderr");
    const auto line = stranger.WaitForLine(
        [](const std::string& l) { return l.rfind("{", 0) == 0; }, milliseconds(30000));
    ASSERT_TRUE(line.has_value()) << "the intruder gave no report";
    intruder = nlohmann::json::parse(*line);
  }
  if (secured) std::printf("intruder on the band's network: %s\n", intruder.dump().c_str());
  EXPECT_EQ(intruder["writer"], true) << "the attack did not even start";
  EXPECT_EQ(intruder["matched_readers"], 0);
  for (const auto& topic : intruder["topics"]) {
    EXPECT_EQ(topic.get<std::string>().find("tentacle/"), std::string::npos) << topic;
  }

  // Just before the cut: sensing's envelope reaches control on the desktop (the newest report,
  // at most one report period old).
  const std::int64_t cut_at_ns = t0_ns + static_cast<std::int64_t>(kCutAtS * 1e9);
  while (RealtimeNs() < cut_at_ns - 100'000'000) std::this_thread::sleep_for(milliseconds(20));
  auto before = monitor.Latest();
  ASSERT_TRUE(before.has_value());
  const json* envelope = FindEndpoint(*before, "control", "tentacle/emg/envelope", "reader");
  ASSERT_NE(envelope, nullptr);
  EXPECT_EQ((*envelope)["alive_writers"], 1);
  EXPECT_GT((*envelope)["rate_hz"].get<double>(), 900.0);
  const auto missed_before = (*envelope)["deadline_missed_total"].get<std::uint64_t>();
  while (RealtimeNs() < cut_at_ns) std::this_thread::sleep_for(milliseconds(1));

  // The link goes down somewhere while `ip` runs (a few ms to start it here); the stop is
  // measured from when it surely is down.
  const std::int64_t cut_begin_ns = RealtimeNs();
  ASSERT_EQ(hosts.Cut("board"), "");
  const std::int64_t cut_ns = RealtimeNs();
  std::printf("board link cut %.3f s after the time zero (ip took %.1f ms)\n",
              static_cast<double>(cut_ns - t0_ns) / 1e9,
              static_cast<double>(cut_ns - cut_begin_ns) / 1e6);

  // The desktop reports the lost liveliness and the missed deadlines.
  const json* last_envelope = nullptr;
  auto reported = monitor.WaitFor(
      [&](const json& s) {
        const json* sensing = FindProcess(s, "sensing");
        const json* e = FindEndpoint(s, "control", "tentacle/emg/envelope", "reader");
        return sensing != nullptr && (*sensing)["state"] == "gone" && e != nullptr &&
               (*e)["alive_writers"] == 0 &&
               (*e)["deadline_missed_total"].get<std::uint64_t>() > missed_before;
      },
      milliseconds(5000));
  const double reported_after_s = static_cast<double>(RealtimeNs() - cut_ns) / 1e9;
  ASSERT_TRUE(reported.has_value())
      << "the desktop did not report sensing gone with missed deadlines; last snapshot: "
      << monitor.Latest().value_or(json()).dump();
  last_envelope = FindEndpoint(*reported, "control", "tentacle/emg/envelope", "reader");
  std::printf(
      "desktop: sensing gone, control's envelope reader without an alive writer and %llu "
      "deadline(s) missed since the cut, reported %.2f s after it\n",
      static_cast<unsigned long long>(
          (*last_envelope)["deadline_missed_total"].get<std::uint64_t>() - missed_before),
      reported_after_s);

  // The session ends with the scenario; its summary shows the grasp made across the hosts.
  auto status = desktop.Wait(milliseconds(static_cast<int>((kScenarioS - kCutAtS + 30) * 1000)));
  ASSERT_TRUE(status.has_value()) << "the desktop's session did not end";
  const auto document = ReadJsonFile(dir + "/summary.json");
  ASSERT_TRUE(document.has_value()) << "no summary from the desktop";
  const json& summary = *document;
  std::printf("summary: %s\n", summary.dump().c_str());
  EXPECT_EQ(summary["calibration"], "accepted");
  EXPECT_EQ(summary["contact_detected"], true);
  ASSERT_TRUE(summary["contact_detection_delay_ms"].is_number());
  EXPECT_LE(summary["contact_detection_delay_ms"].get<double>(), 100.0);
  EXPECT_EQ(summary["zones_visited"], json({0, 1, 2, 3}));
  EXPECT_EQ(summary["max_active_tactors"], 3);  // the band's tactors, driven across the link

  // The motors: moving when the link went, stopped within one command deadline (20 ms) plus
  // 10 ms, for lack of a fresh command, and still stopped at the end.
  const auto rows = ReadMotorCsv(dir + "/desktop/motor.csv");
  ASSERT_FALSE(rows.empty()) << "no motor log";
  const double cut_s = static_cast<double>(cut_ns - t0_ns) / 1e9;
  std::optional<MotorRow> last_before, first_stop;
  bool moved_after_stop = false;
  const double cut_begin_s = static_cast<double>(cut_begin_ns - t0_ns) / 1e9;
  for (const auto& row : rows) {
    if (row.t_s < cut_begin_s) {
      last_before = row;
    } else if (!first_stop && row.velocity == 0.0) {
      first_stop = row;
    } else if (first_stop && row.velocity != 0.0) {
      moved_after_stop = true;
    }
  }
  ASSERT_TRUE(last_before.has_value());
  EXPECT_GT(last_before->velocity, 0.0) << "the tentacle was not coiling when the link was cut";
  ASSERT_TRUE(first_stop.has_value()) << "the motors never stopped after the cut";
  // While the intruder published its coil commands the motors stayed at rest.
  int rows_under_attack = 0;
  double turned_under_attack = 0.0;
  std::optional<double> attack_start_deg;
  for (const auto& row : rows) {
    if (row.t_s < kIntruderFromS || row.t_s > kIntruderFromS + kIntruderForS) continue;
    ++rows_under_attack;
    if (!attack_start_deg) attack_start_deg = row.rotation_deg;
    turned_under_attack =
        std::max(turned_under_attack, std::abs(row.rotation_deg - *attack_start_deg));
    EXPECT_EQ(row.velocity, 0.0) << "moving at " << row.t_s << " s, under the intruder's commands";
  }
  if (secured) {
    EXPECT_GT(rows_under_attack, 100) << "no motor log while the intruder published";
    EXPECT_LT(turned_under_attack, 1.0);
  }
  std::printf("motors under the intruder's commands: %d samples, turned %.2f deg at most\n",
              rows_under_attack, turned_under_attack);
  const double stop_after_ms = (first_stop->t_s - cut_s) * 1000.0;
  std::printf("motors: %.3f rad/s at the cut, goal zero %.1f ms after it (stop reason %d)\n",
              last_before->velocity, stop_after_ms, first_stop->stop_reason);
  EXPECT_LE(stop_after_ms, 20.0 + 10.0);
  EXPECT_EQ(first_stop->stop_reason, 2) << "expected STOP_COMMAND_STALE";
  EXPECT_FALSE(moved_after_stop) << "the motors moved again with the board cut off";

  // Stopped on request, every service ended (tentacle-launch's status for that is 130). The
  // launcher gives each service 3 s; a secured participant cut off from its peers took longer
  // to end than the default grace here, so the grace covers the launcher's own.
  EXPECT_EQ(board.Stop(std::chrono::seconds(15)), 130);
  EXPECT_EQ(band.Stop(std::chrono::seconds(15)), 130);
}

// Unsecured, with a busy process beside the hosts: the stop on the cut must hold on a loaded
// machine too.
TEST(ThreeHosts, GraspAcrossNamespacesThenTheBoardLinkIsCut) { RunThreeHosts("plain", false, 1); }

// Secured, as deploy/three-host runs by default, with a stranger on the band's network. No busy
// process: the secured rig's crypto with one beside it was more than the 2-core reference VM
// gives (a fresh-clone CI run: 2 521 misses, EMG->bus p99 7.4 ms, a stop before the cut).
TEST(ThreeHosts, SecuredGraspAStrangerOnTheNetworkAndTheCut) { RunThreeHosts("secured", true, 0); }

}  // namespace
}  // namespace tentacle::testing
