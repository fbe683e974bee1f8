// The supervisor with /bin/sh as the services: order and ready lines, prefixed output, restart
// policy, the session ending the run, an essential service dying, and stop on request.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <thread>

#include "tentacle/config/launch.pb.h"
#include "tentacle/config/text_config.h"
#include "tentacle/launch/supervisor.h"

namespace tentacle::launch {
namespace {

ServiceSpec Shell(const std::string& name, const std::string& script) {
  ServiceSpec spec;
  spec.name = name;
  spec.path = "/bin/sh";
  spec.args = {"-c", script};
  spec.restart_delay_s = 0.05;
  spec.stop_timeout_s = 1.0;
  return spec;
}

struct Lines {
  std::mutex mutex;
  std::vector<std::string> lines;
  std::function<void(const std::string&)> Sink() {
    return [this](const std::string& line) {
      std::lock_guard<std::mutex> lock(mutex);
      lines.push_back(line);
    };
  }
  bool Has(const std::string& text) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& line : lines) {
      if (line.find(text) != std::string::npos) return true;
    }
    return false;
  }
  int IndexOf(const std::string& text) {
    std::lock_guard<std::mutex> lock(mutex);
    for (std::size_t i = 0; i < lines.size(); ++i) {
      if (lines[i].find(text) != std::string::npos) return static_cast<int>(i);
    }
    return -1;
  }
};

TEST(Supervisor, SessionEndsTheRunAndOutputIsPrefixed) {
  Lines lines;
  auto server = Shell("server", "echo ready; while true; do sleep 0.05; done");
  server.ready_pattern = "ready";
  auto session = Shell("session", "echo working; sleep 0.2; exit 3");
  session.session = true;
  Supervisor supervisor({server, session}, lines.Sink());
  Outcome outcome = supervisor.Run([] { return false; });
  EXPECT_EQ(outcome.exit_code, 3);
  EXPECT_NE(outcome.reason.find("session"), std::string::npos);
  EXPECT_TRUE(lines.Has("server   | ready"));
  EXPECT_TRUE(lines.Has("session  | working"));
  // The server was ready before the session started, and stopped at the end.
  EXPECT_LT(lines.IndexOf("server   | ready"), lines.IndexOf("started session"));
  EXPECT_TRUE(lines.Has("stopped server"));
  EXPECT_EQ(supervisor.pid_of("server"), -1);
}

TEST(Supervisor, RestartsAFailingServiceUpToItsLimit) {
  Lines lines;
  auto flaky = Shell("flaky", "echo run; exit 1");
  flaky.max_restarts = 2;
  Supervisor supervisor({flaky}, lines.Sink());
  Outcome outcome = supervisor.Run([] { return false; });
  EXPECT_EQ(supervisor.restarts_of("flaky"), 2);
  EXPECT_TRUE(lines.Has("restarting (2/2)"));
  EXPECT_NE(outcome.reason.find("every service has ended"), std::string::npos);
}

TEST(Supervisor, EssentialServiceDeathStopsEverything) {
  Lines lines;
  auto worker = Shell("worker", "while true; do sleep 0.05; done");
  auto essential = Shell("core", "sleep 0.2; exit 2");
  essential.essential = true;
  essential.restart = Restart::kNever;
  Supervisor supervisor({worker, essential}, lines.Sink());
  Outcome outcome = supervisor.Run([] { return false; });
  EXPECT_EQ(outcome.exit_code, 1);
  EXPECT_NE(outcome.reason.find("essential service core"), std::string::npos);
  EXPECT_TRUE(lines.Has("stopped worker"));
}

TEST(Supervisor, NotReadyInTimeIsAnError) {
  Lines lines;
  auto slow = Shell("slow", "sleep 5");
  slow.ready_pattern = "never printed";
  slow.ready_timeout_s = 0.3;
  Supervisor supervisor({slow}, lines.Sink());
  Outcome outcome = supervisor.Run([] { return false; });
  EXPECT_EQ(outcome.exit_code, 1);
  EXPECT_NE(outcome.reason.find("did not get ready"), std::string::npos);
}

TEST(Supervisor, StopRequestEndsEveryServiceEvenOneIgnoringSigterm) {
  Lines lines;
  auto stubborn = Shell("stubborn", "trap '' TERM; echo up; while true; do sleep 0.05; done");
  stubborn.ready_pattern = "up";
  stubborn.stop_timeout_s = 0.3;
  std::atomic<bool> stop{false};
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    stop = true;
  });
  Supervisor supervisor({stubborn}, lines.Sink());
  Outcome outcome = supervisor.Run([&] { return stop.load(); });
  stopper.join();
  EXPECT_EQ(outcome.exit_code, 130);
  EXPECT_TRUE(lines.Has("killing it"));
  EXPECT_EQ(supervisor.pid_of("stubborn"), -1);
}

TEST(Manifest, ResolvesAndValidates) {
  config::LaunchManifest manifest;
  config::ParseText(R"(
    name: "t"
    env: "A=${DOMAIN}"
    services { name: "one" command: "sh" args: "-c" args: "echo ${RUN_DIR}" host: "desk" }
    services { name: "two" command: "sh" host: "board" }
  )",
                    "inline", manifest);
  Variables vars{{"DOMAIN", "7"}, {"RUN_DIR", "/tmp/x"}};
  auto all = ResolveServices(manifest, "", "/nonexistent", vars);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].args[1], "echo /tmp/x");
  EXPECT_EQ(all[0].env[0], "A=7");
  auto desk = ResolveServices(manifest, "desk", "/nonexistent", vars);
  ASSERT_EQ(desk.size(), 1u);
  EXPECT_EQ(desk[0].name, "one");

  config::LaunchManifest bad;
  config::ParseText(R"(services { name: "x" command: "no-such-binary-anywhere" })", "b", bad);
  try {
    ResolveServices(bad, "", "/nonexistent", vars);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no-such-binary-anywhere"), std::string::npos);
  }
  EXPECT_EQ(Expand("${NOPE:-${RUN_DIR}/a}", vars), "/tmp/x/a");
  EXPECT_EQ(Expand("${DOMAIN:-9}", vars), "7");
  config::ParseText(R"(services { name: "x" command: "sh" args: "${NOPE}" })", "b", bad);
  EXPECT_THROW(ResolveServices(bad, "", "", vars), std::invalid_argument);
  config::ParseText(R"(services { name: "x" command: "sh" } services { name: "x" command: "sh" })",
                    "b", bad);
  EXPECT_THROW(ResolveServices(bad, "", "", vars), std::invalid_argument);
}

// Real time is on unless the manifest or the service turns it off; off reaches the service as
// TENTACLE_REALTIME=off, which libs/app honours.
TEST(Manifest, RealtimeOffReachesTheServiceEnvironment) {
  auto has_off = [](const ServiceSpec& spec) {
    return std::find(spec.env.begin(), spec.env.end(), "TENTACLE_REALTIME=off") != spec.env.end();
  };
  config::LaunchManifest on;
  config::ParseText(R"(
    services { name: "a" command: "sh" }
    services { name: "b" command: "sh" realtime: false }
  )",
                    "on", on);
  auto services = ResolveServices(on, "", "/nonexistent", {});
  EXPECT_FALSE(has_off(services[0]));
  EXPECT_TRUE(has_off(services[1]));
  config::LaunchManifest off;
  config::ParseText(R"(
    realtime: false
    services { name: "a" command: "sh" }
    services { name: "b" command: "sh" realtime: true }
  )",
                    "off", off);
  services = ResolveServices(off, "", "/nonexistent", {});
  EXPECT_TRUE(has_off(services[0]));
  EXPECT_FALSE(has_off(services[1]));
}

}  // namespace
}  // namespace tentacle::launch
