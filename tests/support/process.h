// Child processes for multi-process tests: start an executable with arguments and environment,
// read its stdout line by line with timeouts, signal it, and always end it (the destructor sends
// SIGTERM, then SIGKILL), so no test leaves a process behind. Built on tentacle::process::Child;
// this adds the reader thread and the line queue the tests wait on.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "tentacle/process/child.h"

namespace tentacle::testing {

class ChildProcess {
 public:
  /// Starts `path` with `args`; `env` entries ("NAME=value") are added to the environment.
  /// stdout is captured line by line; stderr goes to `stderr_file` (or is inherited when empty).
  /// Throws process::SpawnError when `path` cannot be run.
  ChildProcess(std::string path, std::vector<std::string> args, std::vector<std::string> env = {},
               std::string stderr_file = "");
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return child_.pid(); }
  bool Signal(int signal_number);
  /// Waits for the process to exit; returns its exit status (or 128+signal), nullopt on timeout.
  std::optional<int> Wait(std::chrono::milliseconds timeout);
  /// SIGTERM, wait up to `grace`, then SIGKILL; returns the exit status.
  int Stop(std::chrono::milliseconds grace = std::chrono::milliseconds(3000));
  bool running();

  /// The next stdout line, waiting up to `timeout`; nullopt on timeout or end of output.
  std::optional<std::string> NextLine(std::chrono::milliseconds timeout);
  /// Reads lines until `predicate` holds for one (returned) or `timeout` passes.
  std::optional<std::string> WaitForLine(const std::function<bool(const std::string&)>& predicate,
                                         std::chrono::milliseconds timeout);
  /// Consumes every pending line and returns the newest (nullopt when none is pending).
  std::optional<std::string> DrainToLatest();
  /// Every stdout line read so far (also those consumed by NextLine).
  std::vector<std::string> AllLines();

 private:
  void ReadLoop();

  process::Child child_;
  std::thread reader_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::string> pending_;
  std::vector<std::string> all_;
  bool eof_ = false;
};

/// Path of a built executable (TENTACLE_BIN_DIR/name).
std::string BinPath(const std::string& name);

/// `count` busy processes at normal priority beside a test, the lab computer that is never idle
/// (`sh -c 'while :; do :; done'`); each ends with the returned objects, and after `max_s`
/// seconds at the latest (coreutils timeout), whatever happens to the test.
std::vector<std::unique_ptr<ChildProcess>> StartBusyProcesses(int count, int max_s = 600);

}  // namespace tentacle::testing
