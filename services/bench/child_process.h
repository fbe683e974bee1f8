// The benchmark's subscriber process: fork/exec with a pipe each way, and reaping that cannot
// hang (stdin closed, then SIGTERM, then SIGKILL). All of the benchmark's child handling is in
// this one file.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/spdlog.h>

#include "bench.h"
#include "pipe_lines.h"

namespace tentacle::bench {

inline std::string DescribeStatus(int status) {
  if (status < 0) return "unknown status";
  if (WIFEXITED(status)) return "exit code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "signal " + std::to_string(WTERMSIG(status));
  return "status " + std::to_string(status);
}

// The subscriber process. Whatever happens, the parent ends it and reaps it: politely (stdin
// closed), then SIGTERM, then SIGKILL.
class ChildProcess {
 public:
  static std::unique_ptr<ChildProcess> Spawn(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const auto& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
    argv.push_back(nullptr);
    int to_child[2];
    int from_child[2];
    if (::pipe2(to_child, O_CLOEXEC) != 0) throw BenchError("pipe2 failed");
    if (::pipe2(from_child, O_CLOEXEC) != 0) {
      ::close(to_child[0]);
      ::close(to_child[1]);
      throw BenchError("pipe2 failed");
    }
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
      for (int fd : {to_child[0], to_child[1], from_child[0], from_child[1]}) ::close(fd);
      throw BenchError("fork failed");
    }
    if (pid == 0) {
      // The parent is multi-threaded: only async-signal-safe calls until exec.
      ::dup2(to_child[0], STDIN_FILENO);
      ::dup2(from_child[1], STDOUT_FILENO);
      // App blocks SIGINT/SIGTERM for its signal thread; exec would keep them blocked.
      sigset_t none;
      sigemptyset(&none);
      sigprocmask(SIG_SETMASK, &none, nullptr);
      // Dies with the parent even if the parent is SIGKILLed before it can reap us.
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) ::_exit(127);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    ::close(to_child[0]);
    ::close(from_child[1]);
    return std::unique_ptr<ChildProcess>(new ChildProcess(pid, to_child[1], from_child[0]));
  }

  ~ChildProcess() {
    Finish(std::chrono::milliseconds(0));
    if (out_fd_ >= 0) ::close(out_fd_);
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  LineReader& out() { return reader_; }
  /// True once the child has ended (it is reaped then); cheap enough to poll while publishing.
  bool Exited() { return status_.has_value() || WaitExit(std::chrono::milliseconds(0)); }
  int status() const { return status_.value_or(-1); }
  bool Send(const json& message) { return in_fd_ >= 0 && WriteLine(in_fd_, message); }

  /// Waits up to `grace` for the child to exit on its own, then terminates it; returns the
  /// waitpid status (-1 when it cannot be known).
  int Finish(std::chrono::milliseconds grace) {
    if (status_.has_value()) return *status_;
    if (in_fd_ >= 0) {
      ::close(in_fd_);  // EOF on its stdin: the child's cue that the parent is done or gone
      in_fd_ = -1;
    }
    if (WaitExit(grace)) return *status_;
    spdlog::warn("subscriber process {} still running; sending SIGTERM", pid_);
    ::kill(pid_, SIGTERM);
    if (WaitExit(kKillTimeout)) return *status_;
    spdlog::warn("subscriber process {} ignored SIGTERM; sending SIGKILL", pid_);
    ::kill(pid_, SIGKILL);
    int status = 0;
    pid_t reaped = 0;
    do {
      reaped = ::waitpid(pid_, &status, 0);
    } while (reaped < 0 && errno == EINTR);
    status_ = reaped == pid_ ? status : -1;
    return *status_;
  }

 private:
  ChildProcess(pid_t pid, int in_fd, int out_fd)
      : pid_(pid), in_fd_(in_fd), out_fd_(out_fd), reader_(out_fd) {}

  bool WaitExit(std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    for (;;) {
      int status = 0;
      const pid_t reaped = ::waitpid(pid_, &status, WNOHANG);
      if (reaped == pid_) {
        status_ = status;
        return true;
      }
      if (reaped < 0 && errno != EINTR) {
        status_ = -1;
        return true;
      }
      if (Clock::now() >= end) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  pid_t pid_;
  int in_fd_;
  int out_fd_;
  LineReader reader_;
  std::optional<int> status_;
};

}  // namespace tentacle::bench
