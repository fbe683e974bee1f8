// The benchmark's subscriber process on libs/process: a pipe each way (commands in on its stdin,
// JSON lines out on its stdout), and an end that cannot hang (stdin closed, then SIGTERM, then
// SIGKILL).
#pragma once

#include <signal.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "bench.h"
#include "pipe_lines.h"
#include "tentacle/process/child.h"

namespace tentacle::bench {

class ChildProcess {
 public:
  /// Starts `args[0]` with `args[1..]`; BenchError when it cannot run.
  static std::unique_ptr<ChildProcess> Spawn(const std::vector<std::string>& args) {
    process::SpawnOptions options;
    options.path = args.at(0);
    options.args.assign(args.begin() + 1, args.end());
    options.stdin_pipe = true;
    options.stdout_to = process::Output::kPipe;
    options.parent_death_signal = SIGTERM;  // dies with the benchmark, even a SIGKILLed one
    try {
      return std::unique_ptr<ChildProcess>(new ChildProcess(options));
    } catch (const process::SpawnError& error) {
      throw BenchError(error.what());
    }
  }

  ~ChildProcess() { Finish(std::chrono::milliseconds(0)); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return child_.pid(); }
  LineReader& out() { return reader_; }
  /// True once the child has ended (it is reaped then); cheap enough to poll while publishing.
  bool Exited() { return child_.Poll().has_value(); }
  /// How it ended ("exited with status 3"); meaningful once Exited().
  std::string StatusText() const {
    return child_.status() ? child_.status()->Text() : "still running";
  }
  bool Send(const json& message) {
    return child_.stdin_fd() >= 0 && WriteLine(child_.stdin_fd(), message);
  }

  /// Closes its stdin (the child's cue that the parent is done or gone), waits up to `grace`
  /// for it to exit, then terminates it; returns how it ended.
  process::ExitStatus Finish(std::chrono::milliseconds grace) {
    child_.CloseStdin();
    if (auto status = child_.Wait(grace)) return *status;
    spdlog::warn("subscriber process {} still running; sending SIGTERM", child_.pid());
    return child_.Stop(std::chrono::duration_cast<std::chrono::milliseconds>(kKillTimeout));
  }

 private:
  explicit ChildProcess(const process::SpawnOptions& options)
      : child_(options), reader_(child_.stdout_fd()) {}

  process::Child child_;
  LineReader reader_;
};

}  // namespace tentacle::bench
