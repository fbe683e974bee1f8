// fork/exec with an error pipe: the child reports a failed exec's errno through a close-on-exec
// pipe, so the parent knows at once whether the program runs.
#include "tentacle/process/child.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <thread>

extern char** environ;

namespace tentacle::process {
namespace {

std::string NameOf(const std::string& entry) { return entry.substr(0, entry.find('=')); }

// The parent's environment with `overrides` added or replacing entries of the same name.
std::vector<std::string> MergedEnvironment(const std::vector<std::string>& overrides) {
  std::vector<std::string> merged;
  for (char** entry = environ; entry != nullptr && *entry != nullptr; ++entry) {
    const std::string text = *entry;
    bool replaced = false;
    for (const auto& o : overrides) replaced = replaced || NameOf(o) == NameOf(text);
    if (!replaced) merged.push_back(text);
  }
  for (const auto& o : overrides) merged.push_back(o);
  return merged;
}

std::vector<char*> Pointers(std::vector<std::string>& strings) {
  std::vector<char*> pointers;
  for (auto& s : strings) pointers.push_back(s.data());
  pointers.push_back(nullptr);
  return pointers;
}

// In the child: only async-signal-safe calls until exec. Reports `errno` and ends.
[[noreturn]] void Fail(int error_fd) {
  const int error = errno;
  [[maybe_unused]] const ssize_t n = ::write(error_fd, &error, sizeof(error));
  _exit(127);
}

}  // namespace

ExitStatus ExitStatus::FromWaitStatus(int status) {
  ExitStatus result;
  if (WIFSIGNALED(status)) {
    result.signaled = true;
    result.signal = WTERMSIG(status);
  } else if (WIFEXITED(status)) {
    result.code = WEXITSTATUS(status);
  } else {
    result.code = 1;
  }
  return result;
}

std::string ExitStatus::Text() const {
  if (signaled) return std::string("was killed by signal ") + strsignal(signal);
  return "exited with status " + std::to_string(code);
}

void LineSplitter::Feed(const char* data, std::size_t size, const LineCallback& on_line) {
  partial_.append(data, size);
  std::size_t start = 0;
  for (std::size_t nl; (nl = partial_.find('\n', start)) != std::string::npos; start = nl + 1) {
    on_line(std::string_view(partial_).substr(start, nl - start));
  }
  partial_.erase(0, start);
}

void LineSplitter::Finish(const LineCallback& on_line) {
  if (!partial_.empty()) on_line(partial_);
  partial_.clear();
}

Child::Child(const SpawnOptions& options) {
  std::vector<std::string> argv_strings{options.path};
  argv_strings.insert(argv_strings.end(), options.args.begin(), options.args.end());
  std::vector<char*> argv = Pointers(argv_strings);
  std::vector<std::string> env_strings = MergedEnvironment(options.env);
  std::vector<char*> envp = Pointers(env_strings);
  const bool to_file = options.stderr_to == Output::kFile && !options.stderr_file.empty();

  int out[2] = {-1, -1};
  int in[2] = {-1, -1};
  int error_pipe[2];
  if (pipe2(error_pipe, O_CLOEXEC) != 0) {
    throw SpawnError("cannot run " + options.path + ": pipe2: " + std::strerror(errno));
  }
  if ((options.stdout_to == Output::kPipe && pipe2(out, O_CLOEXEC) != 0) ||
      (options.stdin_pipe && pipe2(in, O_CLOEXEC) != 0)) {
    const int error = errno;
    for (int fd : {error_pipe[0], error_pipe[1], out[0], out[1]}) {
      if (fd >= 0) ::close(fd);
    }
    throw SpawnError("cannot run " + options.path + ": pipe2: " + std::strerror(error));
  }
  const pid_t parent = getpid();
  pid_ = fork();
  if (pid_ < 0) {
    const int error = errno;
    for (int fd : {error_pipe[0], error_pipe[1], out[0], out[1], in[0], in[1]}) {
      if (fd >= 0) ::close(fd);
    }
    throw SpawnError("cannot run " + options.path + ": fork: " + std::strerror(error));
  }
  if (pid_ == 0) {
    if (options.own_process_group) setpgid(0, 0);
    if (options.parent_death_signal != 0) {
      prctl(PR_SET_PDEATHSIG, options.parent_death_signal);
      if (getppid() != parent) _exit(127);  // the parent died before the prctl
    }
    if (options.stdout_to == Output::kPipe && dup2(out[1], STDOUT_FILENO) < 0) Fail(error_pipe[1]);
    if (options.stdin_pipe && dup2(in[0], STDIN_FILENO) < 0) Fail(error_pipe[1]);
    if (options.stdout_to == Output::kNull || options.stderr_to == Output::kNull) {
      const int null_fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
      if (null_fd < 0) Fail(error_pipe[1]);
      if (options.stdout_to == Output::kNull) dup2(null_fd, STDOUT_FILENO);
      if (options.stderr_to == Output::kNull) dup2(null_fd, STDERR_FILENO);
    }
    if (options.stderr_to == Output::kStdout) dup2(STDOUT_FILENO, STDERR_FILENO);
    if (to_file) {
      const int fd =
          ::open(options.stderr_file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
      if (fd < 0 || dup2(fd, STDERR_FILENO) < 0) Fail(error_pipe[1]);
    }
    // The parent may block signals in its threads (the stop-signal thread does); the child
    // starts with none blocked.
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    execve(argv[0], argv.data(), envp.data());
    Fail(error_pipe[1]);
  }
  ::close(error_pipe[1]);
  if (out[1] >= 0) ::close(out[1]);
  if (in[0] >= 0) ::close(in[0]);
  stdout_fd_ = out[0];
  stdin_fd_ = in[1];
  int child_errno = 0;
  ssize_t n;
  do {
    n = ::read(error_pipe[0], &child_errno, sizeof(child_errno));
  } while (n < 0 && errno == EINTR);
  ::close(error_pipe[0]);
  if (n == static_cast<ssize_t>(sizeof(child_errno))) {
    // exec failed: reap the child now, so the error leaves no zombie behind.
    int status = 0;
    while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    if (stdout_fd_ >= 0) ::close(stdout_fd_);
    stdout_fd_ = -1;
    CloseStdin();
    throw SpawnError("cannot run " + options.path + ": " + std::strerror(child_errno));
  }
  if (stdout_fd_ >= 0 && options.nonblocking_stdout) {
    fcntl(stdout_fd_, F_SETFL, fcntl(stdout_fd_, F_GETFL) | O_NONBLOCK);
  }
}

Child::~Child() {
  CloseStdin();
  if (pid_ > 0 && !status_) Stop(std::chrono::milliseconds(3000));
  if (stdout_fd_ >= 0) ::close(stdout_fd_);
}

void Child::CloseStdin() {
  if (stdin_fd_ >= 0) ::close(stdin_fd_);
  stdin_fd_ = -1;
}

Child::ReadResult Child::ReadStdout(const LineSplitter::LineCallback& on_line) {
  if (stdout_fd_ < 0) return ReadResult::kEnd;
  char buffer[4096];
  ssize_t n;
  do {
    n = ::read(stdout_fd_, buffer, sizeof(buffer));
  } while (n < 0 && errno == EINTR);
  if (n > 0) {
    stdout_lines_.Feed(buffer, static_cast<std::size_t>(n), on_line);
    return ReadResult::kLines;
  }
  if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return ReadResult::kNothing;
  stdout_lines_.Finish(on_line);
  ::close(stdout_fd_);
  stdout_fd_ = -1;
  return ReadResult::kEnd;
}

bool Child::Signal(int signal_number) {
  return pid_ > 0 && !status_ && ::kill(pid_, signal_number) == 0;
}

std::optional<ExitStatus> Child::Poll() {
  if (status_ || pid_ <= 0) return status_;
  int status = 0;
  if (waitpid(pid_, &status, WNOHANG) == pid_) status_ = ExitStatus::FromWaitStatus(status);
  return status_;
}

std::optional<ExitStatus> Child::Wait(std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (true) {
    if (auto status = Poll()) return status;
    if (std::chrono::steady_clock::now() >= end) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

ExitStatus Child::Stop(std::chrono::milliseconds grace) {
  if (auto status = Poll()) return *status;
  Signal(SIGCONT);
  Signal(SIGTERM);
  if (auto status = Wait(grace)) return *status;
  Signal(SIGKILL);
  int status = 0;
  while (waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
  }
  status_ = ExitStatus::FromWaitStatus(status);
  return *status_;
}

}  // namespace tentacle::process
