// The multi-process tests' child, on tentacle::process::Child with a reader thread.
#include "process.h"

#include <signal.h>

#include <string_view>

namespace tentacle::testing {

namespace {

process::SpawnOptions Options(std::string path, std::vector<std::string> args,
                              std::vector<std::string> env, std::string stderr_file) {
  process::SpawnOptions options;
  options.path = std::move(path);
  options.args = std::move(args);
  options.env = std::move(env);
  options.stdout_to = process::Output::kPipe;
  options.stderr_to = stderr_file.empty() ? process::Output::kInherit : process::Output::kFile;
  options.stderr_file = std::move(stderr_file);
  options.parent_death_signal = SIGKILL;  // die with the test, whatever happens to it
  return options;
}

}  // namespace

ChildProcess::ChildProcess(std::string path, std::vector<std::string> args,
                           std::vector<std::string> env, std::string stderr_file)
    : child_(Options(std::move(path), std::move(args), std::move(env), std::move(stderr_file))) {
  reader_ = std::thread([this] { ReadLoop(); });
}

ChildProcess::~ChildProcess() {
  Stop();
  if (reader_.joinable()) reader_.join();
}

void ChildProcess::ReadLoop() {
  const auto on_line = [this](std::string_view line) {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_.emplace_back(line);
    all_.push_back(pending_.back());
    cv_.notify_all();
  };
  while (child_.ReadStdout(on_line) != process::Child::ReadResult::kEnd) {
  }
  std::lock_guard<std::mutex> lock(mutex_);
  eof_ = true;
  cv_.notify_all();
}

bool ChildProcess::Signal(int signal_number) { return child_.Signal(signal_number); }

std::optional<int> ChildProcess::Wait(std::chrono::milliseconds timeout) {
  const bool reaped_before = child_.status().has_value();
  const auto status = child_.Wait(timeout);
  if (!status) return std::nullopt;
  if (!reaped_before) {
    // The process is gone, but its last output may still be in the pipe: let the reader reach
    // the end of it, so AllLines() after Wait() has everything the process printed.
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, std::chrono::seconds(2), [&] { return eof_; });
  }
  return status->ShellCode();
}

int ChildProcess::Stop(std::chrono::milliseconds grace) {
  if (!child_.status()) child_.Stop(grace);
  return Wait(std::chrono::milliseconds(0)).value_or(-1);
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
