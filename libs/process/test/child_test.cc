// Unit tests of the child-process helper against /bin/sh and coreutils: exit status, signals,
// the timeout of a wait, a missing binary, reaping, and the output streams.
#include "tentacle/process/child.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace tentacle::process {
namespace {

using std::chrono::milliseconds;

SpawnOptions Shell(const std::string& script) {
  SpawnOptions options;
  options.path = "/bin/sh";
  options.args = {"-c", script};
  return options;
}

std::vector<std::string> ReadAll(Child& child) {
  std::vector<std::string> lines;
  while (child.ReadStdout([&](std::string_view line) { lines.emplace_back(line); }) !=
         Child::ReadResult::kEnd) {
  }
  return lines;
}

// True when `pid` is no process at all any more (not even a zombie waiting to be reaped).
bool Gone(pid_t pid) { return ::kill(pid, 0) != 0 && errno == ESRCH; }

TEST(ExitStatus, FromWaitStatusAndText) {
  const ExitStatus exited = ExitStatus::FromWaitStatus(3 << 8);
  EXPECT_FALSE(exited.signaled);
  EXPECT_EQ(exited.code, 3);
  EXPECT_EQ(exited.ShellCode(), 3);
  EXPECT_EQ(exited.Text(), "exited with status 3");
  const ExitStatus killed = ExitStatus::FromWaitStatus(SIGKILL);
  EXPECT_TRUE(killed.signaled);
  EXPECT_EQ(killed.ShellCode(), 128 + SIGKILL);
  EXPECT_EQ(killed.Text(), std::string("was killed by signal ") + strsignal(SIGKILL));
}

TEST(Child, ReportsTheExitCode) {
  Child child(Shell("exit 3"));
  const auto status = child.Wait(milliseconds(5000));
  ASSERT_TRUE(status.has_value());
  EXPECT_FALSE(status->signaled);
  EXPECT_EQ(status->code, 3);
  EXPECT_FALSE(status->success());
  Child ok(Shell("exit 0"));
  ASSERT_TRUE(ok.Wait(milliseconds(5000)).has_value());
  EXPECT_TRUE(ok.status()->success());
}

TEST(Child, ReportsTheSignalThatEndedIt) {
  Child child(Shell("exec sleep 30"));
  EXPECT_TRUE(child.running());
  ASSERT_TRUE(child.Signal(SIGUSR1));
  const auto status = child.Wait(milliseconds(5000));
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(status->signaled);
  EXPECT_EQ(status->signal, SIGUSR1);
  EXPECT_EQ(status->ShellCode(), 128 + SIGUSR1);
  EXPECT_FALSE(child.Signal(SIGTERM)) << "a reaped child takes no signal";
}

TEST(Child, WaitTimesOutWhileItRunsAndStopKillsWhatIgnoresSigterm) {
  Child child(Shell("trap '' TERM; while :; do sleep 0.05; done"));
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(child.Wait(milliseconds(100)).has_value());
  const auto waited = std::chrono::steady_clock::now() - start;
  EXPECT_GE(waited, milliseconds(100));
  EXPECT_LT(waited, milliseconds(2000));
  const ExitStatus status = child.Stop(milliseconds(200));
  EXPECT_TRUE(status.signaled);
  EXPECT_EQ(status.signal, SIGKILL);
  EXPECT_TRUE(Gone(child.pid()));
}

TEST(Child, StopEndsAStoppedChildWithSigterm) {
  Child child(Shell("exec sleep 30"));
  ASSERT_TRUE(child.Signal(SIGSTOP));
  const ExitStatus status = child.Stop(milliseconds(3000));
  EXPECT_TRUE(status.signaled);
  EXPECT_EQ(status.signal, SIGTERM);
}

TEST(Child, AMissingBinaryIsAClearErrorAndLeavesNoChild) {
  SpawnOptions options;
  options.path = "/nonexistent/tentacle-no-such-program";
  try {
    Child child(options);
    FAIL() << "started a missing binary";
  } catch (const SpawnError& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find("/nonexistent/tentacle-no-such-program"), std::string::npos) << what;
    EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
  }
  // The failed child was reaped: nothing is left to wait for.
  int status = 0;
  EXPECT_EQ(waitpid(-1, &status, WNOHANG), -1);
  EXPECT_EQ(errno, ECHILD);
}

TEST(Child, AFileThatIsNotExecutableIsAClearError) {
  const std::string path = ::testing::TempDir() + "/not_executable.sh";
  std::ofstream(path) << "#!/bin/sh\nexit 0\n";
  SpawnOptions options;
  options.path = path;
  try {
    Child child(options);
    FAIL() << "ran a file without the executable bit";
  } catch (const SpawnError& error) {
    EXPECT_NE(std::string(error.what()).find("Permission denied"), std::string::npos)
        << error.what();
  }
}

TEST(Child, NoZombieIsLeftBehind) {
  pid_t waited_pid = -1;
  {
    Child child(Shell("exit 0"));
    waited_pid = child.pid();
    ASSERT_TRUE(child.Wait(milliseconds(5000)).has_value());
    EXPECT_TRUE(Gone(waited_pid));
  }
  pid_t running_pid = -1;
  {
    Child child(Shell("exec sleep 30"));
    running_pid = child.pid();
  }  // the destructor stops and reaps it
  EXPECT_TRUE(Gone(running_pid));
  int status = 0;
  EXPECT_EQ(waitpid(-1, &status, WNOHANG), -1);
}

TEST(Child, StdoutLinesIncludingAnUnterminatedLastOne) {
  SpawnOptions options = Shell("printf 'one\\ntwo\\n\\nthree'");
  options.stdout_to = Output::kPipe;
  Child child(options);
  EXPECT_EQ(ReadAll(child), (std::vector<std::string>{"one", "two", "", "three"}));
  EXPECT_EQ(child.stdout_fd(), -1);
  ASSERT_TRUE(child.Wait(milliseconds(5000)).has_value());
}

TEST(Child, StdinPipeCarriesLinesAndItsCloseIsEndOfFile) {
  // `cat` echoes what it reads and ends only at end of file: its exit proves CloseStdin.
  SpawnOptions options = Shell("cat; echo done");
  options.stdin_pipe = true;
  options.stdout_to = Output::kPipe;
  Child child(options);
  ASSERT_GE(child.stdin_fd(), 0);
  const std::string text = "ping\n";
  ASSERT_EQ(::write(child.stdin_fd(), text.data(), text.size()), static_cast<ssize_t>(text.size()));
  EXPECT_FALSE(child.Wait(milliseconds(200)).has_value());  // still reading
  child.CloseStdin();
  EXPECT_EQ(child.stdin_fd(), -1);
  EXPECT_EQ(ReadAll(child), (std::vector<std::string>{"ping", "done"}));
  const auto status = child.Wait(milliseconds(5000));
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(status->success());
}

TEST(Child, StderrIntoTheStdoutPipeOrAFileOrNowhere) {
  SpawnOptions merged = Shell("echo out; echo err >&2");
  merged.stdout_to = Output::kPipe;
  merged.stderr_to = Output::kStdout;
  Child both(merged);
  EXPECT_EQ(ReadAll(both), (std::vector<std::string>{"out", "err"}));

  const std::string file = ::testing::TempDir() + "/child_test.stderr";
  std::ofstream(file) << "before\n";
  SpawnOptions to_file = Shell("echo out; echo err >&2");
  to_file.stdout_to = Output::kPipe;
  to_file.stderr_to = Output::kFile;
  to_file.stderr_file = file;
  Child separate(to_file);
  EXPECT_EQ(ReadAll(separate), (std::vector<std::string>{"out"}));
  ASSERT_TRUE(separate.Wait(milliseconds(5000)).has_value());
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "before\nerr\n") << "appended";

  SpawnOptions quiet = Shell("echo out; echo err >&2");
  quiet.stdout_to = Output::kNull;
  quiet.stderr_to = Output::kNull;
  Child nothing(quiet);
  EXPECT_EQ(nothing.stdout_fd(), -1);
  ASSERT_TRUE(nothing.Wait(milliseconds(5000)).has_value());
  EXPECT_TRUE(nothing.status()->success());
}

TEST(Child, EnvironmentIsAddedToAndReplaced) {
  ASSERT_EQ(setenv("TENTACLE_CHILD_TEST_KEEP", "kept", 1), 0);
  ASSERT_EQ(setenv("TENTACLE_CHILD_TEST_SET", "old", 1), 0);
  SpawnOptions options =
      Shell("echo $TENTACLE_CHILD_TEST_KEEP $TENTACLE_CHILD_TEST_SET $TENTACLE_CHILD_TEST_NEW");
  options.env = {"TENTACLE_CHILD_TEST_SET=new", "TENTACLE_CHILD_TEST_NEW=added"};
  options.stdout_to = Output::kPipe;
  Child child(options);
  EXPECT_EQ(ReadAll(child), (std::vector<std::string>{"kept new added"}));
}

TEST(Child, NonBlockingStdoutSaysWhenNothingIsThereYet) {
  SpawnOptions options = Shell("sleep 0.3; echo late");
  options.stdout_to = Output::kPipe;
  options.nonblocking_stdout = true;
  Child child(options);
  EXPECT_EQ(child.ReadStdout([](std::string_view) {}), Child::ReadResult::kNothing);
  std::vector<std::string> lines;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  while (std::chrono::steady_clock::now() < end && child.ReadStdout([&](std::string_view line) {
    lines.emplace_back(line);
  }) != Child::ReadResult::kEnd) {
    usleep(5000);
  }
  EXPECT_EQ(lines, (std::vector<std::string>{"late"}));
}

TEST(Child, TheChildStartsWithNoSignalBlocked) {
  sigset_t block, old;
  sigemptyset(&block);
  sigaddset(&block, SIGTERM);
  ASSERT_EQ(pthread_sigmask(SIG_BLOCK, &block, &old), 0);
  Child child(Shell("exec sleep 30"));
  pthread_sigmask(SIG_SETMASK, &old, nullptr);
  ASSERT_TRUE(child.Signal(SIGTERM));
  const auto status = child.Wait(milliseconds(5000));
  ASSERT_TRUE(status.has_value()) << "SIGTERM stayed blocked in the child";
  EXPECT_EQ(status->signal, SIGTERM);
}

}  // namespace
}  // namespace tentacle::process
