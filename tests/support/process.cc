// fork/exec with a stdout pipe, for multi-process tests.
#include "process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

namespace tentacle::testing {

ChildProcess::ChildProcess(std::string path, std::vector<std::string> args,
                           std::vector<std::string> env, std::string stderr_file)
    : path_(std::move(path)) {
  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe2 failed");
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    // Child: die with the test, whatever happens to it.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    dup2(pipe_fds[1], STDOUT_FILENO);
    if (!stderr_file.empty()) {
      int fd = open(stderr_file.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) dup2(fd, STDERR_FILENO);
    }
    // The test may block signals in its threads; the child starts with none blocked.
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    for (const auto& entry : env) putenv(const_cast<char*>(entry.c_str()));
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(path_.c_str()));
    for (auto& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
    argv.push_back(nullptr);
    execv(path_.c_str(), argv.data());
    std::fprintf(stderr, "exec %s failed: %s\n", path_.c_str(), std::strerror(errno));
    _exit(127);
  }
  close(pipe_fds[1]);
  reader_ = std::thread([this, fd = pipe_fds[0]] { ReadLoop(fd); });
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0) Stop();
  if (reader_.joinable()) reader_.join();
}

void ChildProcess::ReadLoop(int fd) {
  std::string partial;
  char buffer[4096];
  while (true) {
    ssize_t n = read(fd, buffer, sizeof(buffer));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    partial.append(buffer, static_cast<std::size_t>(n));
    std::size_t start = 0;
    for (std::size_t nl; (nl = partial.find('\n', start)) != std::string::npos; start = nl + 1) {
      std::lock_guard<std::mutex> lock(mutex_);
      pending_.push_back(partial.substr(start, nl - start));
      all_.push_back(pending_.back());
      cv_.notify_all();
    }
    partial.erase(0, start);
  }
  close(fd);
  std::lock_guard<std::mutex> lock(mutex_);
  if (!partial.empty()) {
    pending_.push_back(partial);
    all_.push_back(partial);
  }
  eof_ = true;
  cv_.notify_all();
}

bool ChildProcess::Signal(int signal_number) {
  return pid_ > 0 && !status_ && kill(pid_, signal_number) == 0;
}

std::optional<int> ChildProcess::Wait(std::chrono::milliseconds timeout) {
  if (status_) return status_;
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (true) {
    int status = 0;
    pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      status_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      // The process is gone, but its last output may still be in the pipe: let the reader reach
      // the end of it, so AllLines() after Wait() has everything the process printed.
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait_for(lock, std::chrono::seconds(2), [&] { return eof_; });
      return status_;
    }
    if (std::chrono::steady_clock::now() >= end) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

int ChildProcess::Stop(std::chrono::milliseconds grace) {
  if (status_) return *status_;
  kill(pid_, SIGCONT);  // a stopped process cannot handle SIGTERM
  kill(pid_, SIGTERM);
  if (auto status = Wait(grace)) return *status;
  kill(pid_, SIGKILL);
  return Wait(std::chrono::milliseconds(5000)).value_or(-1);
}

bool ChildProcess::running() { return !Wait(std::chrono::milliseconds(0)).has_value(); }

std::optional<std::string> ChildProcess::NextLine(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!cv_.wait_for(lock, timeout, [&] { return !pending_.empty() || eof_; })) return std::nullopt;
  if (pending_.empty()) return std::nullopt;
  std::string line = std::move(pending_.front());
  pending_.pop_front();
  return line;
}

std::optional<std::string> ChildProcess::WaitForLine(
    const std::function<bool(const std::string&)>& predicate, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (true) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= end) return std::nullopt;
    auto line = NextLine(std::chrono::duration_cast<std::chrono::milliseconds>(end - now));
    if (!line) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (eof_ && pending_.empty()) return std::nullopt;
      continue;
    }
    if (predicate(*line)) return line;
  }
}

std::optional<std::string> ChildProcess::DrainToLatest() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (pending_.empty()) return std::nullopt;
  std::string latest = std::move(pending_.back());
  pending_.clear();
  return latest;
}

std::vector<std::string> ChildProcess::AllLines() {
  std::lock_guard<std::mutex> lock(mutex_);
  return all_;
}

std::string BinPath(const std::string& name) { return std::string(TENTACLE_BIN_DIR) + "/" + name; }

std::vector<std::unique_ptr<ChildProcess>> StartBusyProcesses(int count, int max_s) {
  std::vector<std::unique_ptr<ChildProcess>> hogs;
  for (int i = 0; i < count; ++i) {
    hogs.push_back(std::make_unique<ChildProcess>(
        "/usr/bin/timeout",
        std::vector<std::string>{std::to_string(max_s), "sh", "-c", "while :; do :; done"}));
  }
  return hogs;
}

}  // namespace tentacle::testing
