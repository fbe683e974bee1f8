// Unit tests of the middleware-free command line: the parser, Cli, the stop request, real time.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>

#include "tentacle/app/cli.h"
#include "tentacle/app/flags.h"
#include "tentacle/app/realtime.h"
#include "tentacle/app/stop_signal.h"

namespace tentacle::app {
namespace {

TEST(Flags, ParsesBothSpellingsAndSwitches) {
  Flags flags;
  std::string name;
  int count = 0;
  double rate = 0;
  bool once = false;
  flags.AddString("name", "", &name);
  flags.AddInt("count", "", &count);
  flags.AddDouble("rate", "", &rate);
  flags.AddBool("once", "", &once);
  const char* argv[] = {"prog", "--name", "sensing", "--count=7", "--rate", "2.5", "--once"};
  EXPECT_EQ(flags.Parse(7, argv), "");
  EXPECT_EQ(name, "sensing");
  EXPECT_EQ(count, 7);
  EXPECT_DOUBLE_EQ(rate, 2.5);
  EXPECT_TRUE(once);
}

TEST(Flags, ErrorsNameTheFlag) {
  Flags flags;
  int count = 0;
  double rate = 0;
  bool once = false;
  flags.AddInt("count", "", &count);
  flags.AddDouble("rate", "", &rate);
  flags.AddBool("once", "", &once);
  const char* unknown[] = {"prog", "--bogus", "1"};
  EXPECT_NE(flags.Parse(3, unknown).find("--bogus"), std::string::npos);
  const char* bad_int[] = {"prog", "--count", "seven"};
  EXPECT_NE(flags.Parse(3, bad_int).find("--count"), std::string::npos);
  const char* nan[] = {"prog", "--rate", "nan"};
  EXPECT_NE(flags.Parse(3, nan).find("--rate"), std::string::npos);
  const char* missing[] = {"prog", "--count"};
  EXPECT_NE(flags.Parse(2, missing).find("needs a value"), std::string::npos);
  const char* switch_value[] = {"prog", "--once=yes"};
  EXPECT_NE(flags.Parse(2, switch_value).find("takes no value"), std::string::npos);
  const char* stray[] = {"prog", "extra"};
  EXPECT_NE(flags.Parse(2, stray).find("extra"), std::string::npos);
}

TEST(Flags, PositionalWhenAllowed) {
  Flags flags;
  std::vector<std::string> rest;
  flags.AllowPositional("MANIFEST", "", &rest);
  const char* argv[] = {"prog", "a.txt", "b.txt"};
  EXPECT_EQ(flags.Parse(3, argv), "");
  ASSERT_EQ(rest.size(), 2u);
  EXPECT_EQ(rest[1], "b.txt");
}

TEST(Flags, UsageListsEveryFlagWithDefault) {
  Flags flags;
  int count = 3;
  flags.AddInt("count", "how many", &count);
  std::string usage = flags.Usage("prog", "Does things.");
  EXPECT_NE(usage.find("--count N"), std::string::npos);
  EXPECT_NE(usage.find("(default: 3)"), std::string::npos);
}

int ParseCli(Cli& cli, std::vector<std::string> args) {
  args.insert(args.begin(), cli.program());
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  return cli.Parse(static_cast<int>(argv.size()), argv.data()).value_or(-1);
}

TEST(Cli, HelpAndVersionWithoutAnyMiddlewareFlag) {
  Cli cli("tentacle-test-tool", "A tool.");
  std::string input;
  cli.flags().AddString("input", "file to read", &input);
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(ParseCli(cli, {"--help"}), 0);
  const std::string usage = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(usage.find("Usage: tentacle-test-tool [flags]"), std::string::npos) << usage;
  for (const char* flag : {"--input", "--log-level", "--help", "--version"}) {
    EXPECT_NE(usage.find(flag), std::string::npos) << flag << " missing from\n" << usage;
  }
  for (const char* flag : {"--domain", "--transport", "--config"}) {
    EXPECT_EQ(usage.find(flag), std::string::npos) << flag << " is a service flag\n" << usage;
  }
  Cli version("tentacle-test-tool", "A tool.");
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(ParseCli(version, {"--version"}), 0);
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "tentacle-test-tool " + Version() + "\n");
}

TEST(Cli, BadFlagsAndLogLevelsAreUsageErrorsNamingThem) {
  Cli cli("tentacle-test-tool", "A tool.");
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(ParseCli(cli, {"--bogus"}), kExitUsage);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(),
            "tentacle-test-tool: unknown flag '--bogus' (see --help)\n");
  Cli level("tentacle-test-tool", "A tool.");
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(ParseCli(level, {"--log-level", "loud"}), kExitUsage);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(),
            "tentacle-test-tool: --log-level: 'loud' is not a log level\n");
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(level.UsageError("--input is required"), kExitUsage);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "tentacle-test-tool: --input is required\n");
}

TEST(Cli, ParsedCommandLineSetsUpTheLogUnderTheProgramsShortName) {
  Cli cli("tentacle-test-logged", "A tool.");
  EXPECT_EQ(cli.name(), "test-logged");
  EXPECT_EQ(ParseCli(cli, {"--log-level", "warn"}), -1) << "nullopt: the program runs";
  EXPECT_EQ(spdlog::default_logger()->name(), "test-logged");
  EXPECT_EQ(spdlog::default_logger()->level(), spdlog::level::warn);
}

TEST(StopSignal, RequestStopEndsTheWaitAtOnce) {
  EXPECT_FALSE(StopRequested());
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(WaitForStop(std::chrono::milliseconds(20)));
  EXPECT_GE(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(20));
  std::thread stopper([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    RequestStop();
  });
  EXPECT_TRUE(WaitForStop(std::chrono::seconds(10)));
  stopper.join();
  EXPECT_TRUE(StopRequested());
}

TEST(Realtime, FlagIsCheckedAndTheThreadGetsWhatWasReported) {
  Flags flags;
  int priority = 0;
  AddRealtimeFlag(flags, &priority);
  const char* argv[] = {"prog", "--rt-priority", "150"};
  ASSERT_EQ(flags.Parse(3, argv), "");
  EXPECT_NE(CheckRealtimePriority(priority).find("--rt-priority: 150"), std::string::npos);
  EXPECT_NE(CheckRealtimePriority(-1), "");
  EXPECT_EQ(CheckRealtimePriority(0), "");
  EXPECT_EQ(CheckRealtimePriority(99), "");

  // Whatever the machine allows, the result tells the truth about the calling thread, and only
  // that thread changes (here a thread of its own, so the test's stays as it was).
  int policy_after = -1, priority_after = -1;
  bool entered = false;
  std::thread loop([&] {
    EXPECT_TRUE(EnterRealtime(0, "test loop"));
    entered = EnterRealtime(10, "test loop");
    sched_param param{};
    pthread_getschedparam(pthread_self(), &policy_after, &param);
    priority_after = param.sched_priority;
  });
  loop.join();
  if (entered) {
    EXPECT_EQ(policy_after, SCHED_FIFO);
    EXPECT_EQ(priority_after, 10);
  } else {
    EXPECT_EQ(policy_after, SCHED_OTHER);
  }
  int policy_here = -1;
  sched_param here{};
  pthread_getschedparam(pthread_self(), &policy_here, &here);
  EXPECT_EQ(policy_here, SCHED_OTHER);
}

int PolicyOfThisThread(int* priority = nullptr) {
  int policy = -1;
  sched_param param{};
  pthread_getschedparam(pthread_self(), &policy, &param);
  if (priority != nullptr) *priority = param.sched_priority;
  return policy;
}

// The process set-up reaches the threads started after it (Fast DDS's, in a service): a thread
// created by the real-time thread runs at its priority.
TEST(Realtime, ProcessSetupIsInheritedByLaterThreads) {
  RealtimeResult result;
  int inherited_policy = -1, inherited_priority = -1;
  std::thread main_like([&] {
    result = EnterProcessRealtime(12, "test");
    std::thread later([&] { inherited_policy = PolicyOfThisThread(&inherited_priority); });
    later.join();
  });
  main_like.join();
  if (result.scheduled) {
    EXPECT_EQ(inherited_policy, SCHED_FIFO);
    EXPECT_EQ(inherited_priority, 12);
  } else {
    EXPECT_EQ(inherited_policy, SCHED_OTHER);
    EXPECT_FALSE(result.reason.empty());  // the warning says why
  }
  EXPECT_EQ(PolicyOfThisThread(), SCHED_OTHER);
}

TEST(Realtime, EnvironmentSwitchTurnsItOff) {
  ASSERT_EQ(setenv("TENTACLE_REALTIME", "off", 1), 0);
  EXPECT_TRUE(RealtimeDisabledByEnvironment());
  int policy = -1;
  RealtimeResult result;
  std::thread t([&] {
    result = EnterProcessRealtime(12, "test");
    EXPECT_TRUE(EnterRealtime(20, "test loop"));  // nothing to refuse: it was not asked
    policy = PolicyOfThisThread();
  });
  t.join();
  EXPECT_FALSE(result.scheduled);
  EXPECT_EQ(policy, SCHED_OTHER);
  ASSERT_EQ(setenv("TENTACLE_REALTIME", "on", 1), 0);
  EXPECT_FALSE(RealtimeDisabledByEnvironment());
  unsetenv("TENTACLE_REALTIME");
}

}  // namespace
}  // namespace tentacle::app
