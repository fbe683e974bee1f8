// RunService's sequence without a running rig: the exit status of a bad flag, --help, a bad
// config and an impossible flag, each before any service (or node) exists, and one service run
// on a node of its own domain (96, loopback) that ends cleanly on a stop request, or with 1 when
// its constructor fails.
#include "tentacle/app/service.h"

#include <gtest/gtest.h>

#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "tentacle/config/sensing_service.pb.h"
#include "tentacle/config/text_config.h"

namespace tentacle::app {
namespace {

using config::SensingServiceConfig;

int g_constructed = 0;
double g_reconnect_period_s = 0.0;

struct CountingService {
  CountingService(App& app, const SensingServiceConfig& config, transport::Node&) {
    ++g_constructed;
    g_reconnect_period_s = config.reconnect_period_s();
    app.RequestStop();  // the stop request ends the wait that follows
  }
};

struct ThrowingService {
  ThrowingService(const SensingServiceConfig&, transport::Node&) {
    throw std::runtime_error("the device is gone");
  }
};

struct RunningService {
  RunningService(App& app, transport::Node&, const int& runs) : app_(app), runs_(runs) {}
  void Run() {
    ++g_constructed;
    runs_seen_ = runs_;
    app_.RequestStop();
  }
  App& app_;
  const int& runs_;
  static inline int runs_seen_ = 0;
};

// Its Run() returns the exit status (a session's verdict).
struct VerdictService {
  VerdictService(App&, transport::Node&, const int& verdict) : verdict_(verdict) {}
  int Run() { return verdict_; }
  const int& verdict_;
};

std::string Write(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/service_test_" + name + ".txtpb";
  std::ofstream(path) << text;
  return path;
}

int RunCounting(const std::string& program, std::vector<std::string> args,
                const std::function<void(SensingServiceConfig&)>& validate = {}) {
  App app(program, "a test service");
  args.insert(args.begin(), program);
  args.insert(args.end(), {"--domain", "96", "--transport", "loopback"});
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  return RunService<CountingService, SensingServiceConfig>(app, static_cast<int>(argv.size()),
                                                           argv.data(), validate);
}

TEST(RunService, ABadFlagIsTwoAndNothingStarts) {
  g_constructed = 0;
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunCounting("tentacle-test-bad-flag", {"--no-such-flag"}), kExitUsage);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("tentacle-test-bad-flag: unknown flag '--no-such-flag'"), std::string::npos)
      << err;
  EXPECT_EQ(g_constructed, 0);
}

TEST(RunService, HelpAndVersionAreZeroAndNothingStarts) {
  g_constructed = 0;
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(RunCounting("tentacle-test-help", {"--help"}), 0);
  const std::string usage = ::testing::internal::GetCapturedStdout();
  for (const char* flag : {"--config", "--domain", "--name", "--log-level", "--version"}) {
    EXPECT_NE(usage.find(flag), std::string::npos) << flag << " missing from\n" << usage;
  }
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(RunCounting("tentacle-test-version", {"--version"}), 0);
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "tentacle-test-version " + Version() + "\n");
  EXPECT_EQ(g_constructed, 0);
}

TEST(RunService, AnUnknownFieldIsABadConfigNamingFileAndField) {
  g_constructed = 0;
  const std::string path = Write("unknown", "no_such_setting: 1\n");
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunCounting("tentacle-test-unknown", {"--config", path}), kExitBadConfig);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find(path + ":1:"), std::string::npos) << err;
  EXPECT_NE(err.find("no_such_setting"), std::string::npos) << err;
  EXPECT_EQ(g_constructed, 0);
}

TEST(RunService, AFailedValidationIsABadConfigNamingFileAndField) {
  g_constructed = 0;
  const std::string path = Write("period", "reconnect_period_s: 0\n");
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunCounting("tentacle-test-period", {"--config", path},
                        [](SensingServiceConfig& c) {
                          config::RequireInRange(c.reconnect_period_s(), "reconnect_period_s", 0,
                                                 3600);
                        }),
            kExitBadConfig);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find(path + ": reconnect_period_s: 0 is outside (0, 3600]"), std::string::npos)
      << err;
  EXPECT_EQ(g_constructed, 0);
}

TEST(RunService, ImpossibleFlagsAreTwoBeforeTheNode) {
  App app("tentacle-test-check", "a test service");
  const char* argv[] = {"tentacle-test-check", "--domain", "96"};
  ::testing::internal::CaptureStderr();
  const int runs = 1;
  EXPECT_EQ(RunServiceWithoutConfig<RunningService>(
                app, 3, argv, [] { return std::string("--rate 0 is outside (0, 10000]"); }, runs),
            kExitUsage);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("--rate 0 is outside (0, 10000]"), std::string::npos) << err;
}

// Only the test below creates DDS participants (own domain, loopback).
TEST(RunService, RunsOnANodeAndStopsCleanlyOrFailsWithOne) {
  g_constructed = 0;
  const std::string path = Write("good", "reconnect_period_s: 2.5\n");
  EXPECT_EQ(RunCounting("tentacle-test-good", {"--config", path}), 0);
  EXPECT_EQ(g_constructed, 1);
  EXPECT_DOUBLE_EQ(g_reconnect_period_s, 2.5);

  App app("tentacle-test-throw", "a test service");
  const char* argv[] = {"tentacle-test-throw", "--domain", "96", "--transport", "loopback"};
  ::testing::internal::CaptureStderr();
  EXPECT_EQ((RunService<ThrowingService, SensingServiceConfig>(app, 5, argv)), kExitFailure);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("the device is gone"), std::string::npos) << err;

  App runner("tentacle-test-run", "a test service");
  const char* run_argv[] = {"tentacle-test-run", "--domain", "96", "--transport", "loopback"};
  const int runs = 7;
  EXPECT_EQ(RunServiceWithoutConfig<RunningService>(runner, 5, run_argv, {}, runs), 0);
  EXPECT_EQ(RunningService::runs_seen_, 7) << "the options reach the service";

  App judge("tentacle-test-verdict", "a test service");
  const char* judge_argv[] = {"tentacle-test-verdict", "--domain", "96", "--transport", "loopback"};
  const int verdict = 3;
  EXPECT_EQ(RunServiceWithoutConfig<VerdictService>(judge, 5, judge_argv, {}, verdict), 3);
}

}  // namespace
}  // namespace tentacle::app
