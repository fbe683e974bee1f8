// Multi-process transport test on loopback (domain 62): a 1 kHz publisher under a 2 ms deadline
// (set by an XML override, data/qos-emg-raw-2ms.xml), a subscriber and the monitor, each its own
// process. Pausing the publisher for 100 ms
// (SIGSTOP) must show up as about 50 missed deadlines on both sides and in the monitor's JSON;
// killing it (SIGKILL) must show it gone in the monitor within one second.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <thread>

#include <nlohmann/json.hpp>

#include "monitor_stream.h"
#include "process.h"

namespace tentacle::testing {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;

constexpr const char* kDomain = "62";

std::uint64_t Missed(const json& snapshot, const std::string& process, const std::string& role) {
  const json* e = FindEndpoint(snapshot, process, "tentacle/emg/raw", role);
  return e == nullptr ? 0 : (*e)["deadline_missed_total"].get<std::uint64_t>();
}

// Health reports come once per second: two periods later, the newest snapshot carries figures
// of everything that happened before the wait.
json SettledSnapshot(MonitorStream& monitor) {
  std::this_thread::sleep_for(milliseconds(2200));
  auto snapshot = monitor.Latest();
  EXPECT_TRUE(snapshot.has_value());
  return snapshot.value_or(json::object());
}

TEST(TransportMultiprocess, PauseCountsMissesAndKillShowsGone) {
  const std::string profiles =
      std::string(TENTACLE_SOURCE_DIR) + "/tests/integration/data/qos-emg-raw-2ms.xml";
  const std::vector<std::string> common = {"--domain", kDomain,          "--log-level",
                                           "warn",     "--qos-profiles", profiles};
  MonitorStream monitor(kDomain);
  std::vector<std::string> sub_args = common;
  ChildProcess subscriber(BinPath("tentacle-demo-relay"), sub_args);
  std::vector<std::string> pub_args = common;
  pub_args.insert(pub_args.end(), {"--rate", "1000"});
  ChildProcess publisher(BinPath("tentacle-demo-source"), pub_args);

  // Both processes alive, data flowing at about 1 kHz.
  auto flowing = monitor.WaitFor(
      [](const json& s) {
        const json* r = FindEndpoint(s, "demo-relay", "tentacle/emg/raw", "reader");
        const json* w = FindEndpoint(s, "demo-source", "tentacle/emg/raw", "writer");
        return r != nullptr && w != nullptr && (*r)["rate_hz"].get<double>() > 900 &&
               (*w)["rate_hz"].get<double>() > 900 && (*r)["alive_writers"] == 1;
      },
      milliseconds(20000));
  ASSERT_TRUE(flowing.has_value()) << "no 1 kHz flow seen by the monitor; last snapshot: "
                                   << monitor.Latest().value_or(json()).dump();
  // The override reached both processes.
  EXPECT_DOUBLE_EQ(
      (*FindEndpoint(*flowing, "demo-source", "tentacle/emg/raw", "writer"))["deadline_ms"]
          .get<double>(),
      2.0);
  EXPECT_DOUBLE_EQ(
      (*FindEndpoint(*flowing, "demo-relay", "tentacle/emg/raw", "reader"))["deadline_ms"]
          .get<double>(),
      2.0);

  // A control window as long as the pause window, to know the steady-state misses here.
  json before_control = SettledSnapshot(monitor);
  json after_control = SettledSnapshot(monitor);
  const std::uint64_t control_sub = Missed(after_control, "demo-relay", "reader") -
                                    Missed(before_control, "demo-relay", "reader");
  const std::uint64_t control_pub = Missed(after_control, "demo-source", "writer") -
                                    Missed(before_control, "demo-source", "writer");

  const auto stop_at = std::chrono::steady_clock::now();
  ASSERT_TRUE(publisher.Signal(SIGSTOP));
  std::this_thread::sleep_for(milliseconds(100));
  ASSERT_TRUE(publisher.Signal(SIGCONT));
  // The pause as this process saw it (the sleep can overrun on a loaded machine).
  const double pause_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - stop_at).count();
  json after_pause = SettledSnapshot(monitor);
  const std::uint64_t pause_sub =
      Missed(after_pause, "demo-relay", "reader") - Missed(after_control, "demo-relay", "reader");
  const std::uint64_t pause_pub =
      Missed(after_pause, "demo-source", "writer") - Missed(after_control, "demo-source", "writer");
  std::printf("steady-state misses per window: subscriber %llu, publisher %llu\n",
              static_cast<unsigned long long>(control_sub),
              static_cast<unsigned long long>(control_pub));
  std::printf("misses in the window with the 100 ms pause: subscriber %llu, publisher %llu\n",
              static_cast<unsigned long long>(pause_sub),
              static_cast<unsigned long long>(pause_pub));
  // 100 ms under a 2 ms deadline: 50 periods (the pause is at least 100 ms, so at least 45 after
  // rounding of the gap edges), plus what the machine's own jitter causes in such a window.
  // The upper bound allows for the pause overrunning and for resuming (the stopped process is
  // scheduled again only when a core is free).
  const auto expected = static_cast<std::uint64_t>(pause_ms / 2.0);
  std::printf("pause seen by the test: %.1f ms, i.e. %llu periods of 2 ms\n", pause_ms,
              static_cast<unsigned long long>(expected));
  // (A 2 ms deadline is below what this kind of machine keeps, docs/transport.md: the window
  // around the pause can gather a few tens of jitter misses on its own; one CI run saw 26.)
  EXPECT_GE(pause_sub, 45u);
  EXPECT_LE(pause_sub, expected + 40u + 2 * control_sub);
  EXPECT_GE(pause_pub, 45u);
  EXPECT_LE(pause_pub, expected + 40u + 2 * control_pub);
  // The monitor's JSON carries the figures the processes measured: the same object checked.
  EXPECT_EQ((*FindProcess(after_pause, "demo-source"))["state"], "alive");

  // SIGKILL: gone within one second in the monitor.
  ASSERT_TRUE(publisher.Signal(SIGKILL));
  const auto killed_at = std::chrono::steady_clock::now();
  auto gone = monitor.WaitFor(
      [](const json& s) {
        const json* p = FindProcess(s, "demo-source");
        return p != nullptr && (*p)["state"] == "gone";
      },
      milliseconds(5000));
  const double seen_after_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_at).count();
  ASSERT_TRUE(gone.has_value()) << "the killed publisher was never shown as gone";
  std::printf("killed publisher shown as gone after %.3f s\n", seen_after_s);
  EXPECT_LT(seen_after_s, 1.0);
  // The subscriber is still alive and sees no alive writer any more.
  auto lonely = monitor.WaitFor(
      [](const json& s) {
        const json* r = FindEndpoint(s, "demo-relay", "tentacle/emg/raw", "reader");
        const json* p = FindProcess(s, "demo-relay");
        return r != nullptr && p != nullptr && (*p)["state"] == "alive" &&
               (*r)["alive_writers"] == 0;
      },
      milliseconds(5000));
  EXPECT_TRUE(lonely.has_value());

  EXPECT_EQ(subscriber.Stop(), 0);
}

}  // namespace
}  // namespace tentacle::testing
