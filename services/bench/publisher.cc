// The publisher process: starts the subscriber process, runs the rounds under a hard timeout,
// and turns the figures into the one JSON report line and the exit code.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <climits>
#include <condition_variable>
#include <cstdlib>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include "bench.h"
#include "child_process.h"
#include "pipe_lines.h"
#include "round.h"

namespace tentacle::bench {

namespace {

// Hard limit on the whole run, independent of the main thread: a DDS call that never returns
// must not leave the benchmark (and its child) hanging in CI.
class Watchdog {
 public:
  Watchdog(Clock::time_point deadline, std::function<void()> on_expiry)
      : thread_([this, deadline, on_expiry = std::move(on_expiry)] {
          std::unique_lock<std::mutex> lock(mutex_);
          if (!wake_.wait_until(lock, deadline, [this] { return cancelled_; })) on_expiry();
        }) {}
  ~Watchdog() { Cancel(); }
  Watchdog(const Watchdog&) = delete;
  Watchdog& operator=(const Watchdog&) = delete;

  void Cancel() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      cancelled_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

 private:
  std::mutex mutex_;
  std::condition_variable wake_;
  bool cancelled_ = false;
  std::thread thread_;  // last: starts once the members it uses exist
};

std::string SelfPath() {
  std::vector<char> buffer(PATH_MAX + 1, '\0');
  const ssize_t n = ::readlink("/proc/self/exe", buffer.data(), PATH_MAX);
  if (n <= 0) throw BenchError("cannot find this executable (/proc/self/exe)");
  return std::string(buffer.data(), static_cast<std::size_t>(n));
}

std::vector<std::string> SubscriberArgs(const Config& config) {
  const auto level = spdlog::level::to_string_view(spdlog::get_level());
  // A name of its own, so both processes are told apart on the domain (63 characters at most).
  std::vector<std::string> args = {SelfPath(), "--role", "subscriber"};
  auto add = [&args](const char* flag, std::string value) {
    args.emplace_back(flag);
    args.push_back(std::move(value));
  };
  add("--name", config.name.substr(0, 59) + "-sub");
  add("--domain", std::to_string(config.domain));
  add("--transport", std::string(transport::TransportName(config.transport)));
  add("--rate-hz", std::to_string(config.rate_hz));
  add("--duration-s", std::to_string(config.duration_s));
  add("--log-level", std::string(level.data(), level.size()));
  if (!config.profiles_file.empty()) add("--qos-profiles", config.profiles_file);
  if (!config.security_dir.empty()) add("--security", config.security_dir);
  return args;
}

bool HasLatency(const json& report, const std::string& path) {
  return report.contains(path) && report[path].contains("p50_us") &&
         report[path]["p50_us"].is_number();
}

}  // namespace

int RunPublisher(const Config& config, const std::vector<std::string>& paths, bool alternating,
                 bool check, const tentacle::app::App& app, int json_fd) {
  json report = json::object();
  std::string failure;
  std::unique_ptr<ChildProcess> child;
  try {
    child = ChildProcess::Spawn(SubscriberArgs(config));
  } catch (const std::exception& error) {
    failure = error.what();
  }

  if (child != nullptr) {
    // Slice warm-ups add 2 %; the rest is the worst case of every wait of a round.
    const double path_budget_s =
        1.05 * config.duration_s +
        std::chrono::duration<double>(kWarmUp + kMatchTimeout + kDrainTimeout + kReplyTimeout)
            .count();
    const auto hard_deadline =
        Clock::now() +
        std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
            static_cast<double>(paths.size()) * path_budget_s +
            std::chrono::duration<double>(kReapTimeout + kKillTimeout).count() + 10.0));
    const pid_t pid = child->pid();
    Watchdog watchdog(hard_deadline, [pid, json_fd] {
      spdlog::error("hard timeout: killing subscriber process {} and giving up", pid);
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
      WriteLine(json_fd, {{"ok", false}, {"error", "hard timeout"}});
      std::_Exit(kError);
    });

    std::vector<std::vector<std::string>> rounds;
    if (alternating) {
      rounds.push_back(paths);
    } else {
      for (const auto& path : paths) rounds.push_back({path});
    }
    for (const auto& round : rounds) {
      try {
        const json results = RunRound(round, kSlice, config, *child, app);
        for (const auto& path : round) {
          report[path] = results.at(path);
          spdlog::info("{}: {}", path, report[path].dump());
        }
      } catch (const std::exception& error) {
        spdlog::error("{}: {}", fmt::join(round, " + "), error.what());
        for (const auto& path : round) report[path] = {{"error", error.what()}};
        failure = error.what();
        break;  // the child's state is unknown now
      }
    }
    if (failure.empty()) child->Send({{"cmd", "quit"}});
    // After a failure the child only has to notice EOF on its stdin (within 100 ms).
    const process::ExitStatus status =
        child->Finish(failure.empty() ? std::chrono::milliseconds(kReapTimeout)
                                      : std::chrono::milliseconds(1000));
    watchdog.Cancel();
    if (failure.empty() && !status.success()) {
      failure = "subscriber process failed (" + status.Text() + ")";
      spdlog::error("{}", failure);
    }
  }

  report["rate_hz"] = config.rate_hz;
  report["duration_s"] = config.duration_s;
  report["transport"] = std::string(transport::TransportName(config.transport));
  report["schedule"] = alternating ? "alternating" : "sequential";
  // The cost of DDS Security: each secured path's p50 over its unsecured one.
  for (const std::string& base : {kLibraryPath, kBarePath}) {
    const std::string secured = base + kSecuredSuffix;
    if (HasLatency(report, base) && HasLatency(report, secured) &&
        report[base]["p50_us"].get<double>() > 0) {
      report["security_p50_ratio"][base] = Round(
          report[secured]["p50_us"].get<double>() / report[base]["p50_us"].get<double>(), 1000.0);
    }
  }
  report["p50_ratio"] = nullptr;
  if (HasLatency(report, kLibraryPath) && HasLatency(report, kBarePath) &&
      report[kBarePath]["p50_us"].get<double>() > 0) {
    report["p50_ratio"] = Round(
        report[kLibraryPath]["p50_us"].get<double>() / report[kBarePath]["p50_us"].get<double>(),
        1000.0);
  }

  int code = kOk;
  if (!failure.empty()) {
    report["error"] = failure;
    code = kError;
  }
  for (const std::string& path : paths) {
    if (code != kOk || !report.contains(path)) break;
    const json& figures = report[path];
    if (figures.value("lost", std::uint64_t{0}) > 0 ||
        figures.value("out_of_order", std::uint64_t{0}) > 0) {
      spdlog::error("{}: {} of {} samples lost, {} out of order", path,
                    figures.value("lost", std::uint64_t{0}),
                    figures.value("sent", std::uint64_t{0}),
                    figures.value("out_of_order", std::uint64_t{0}));
      code = kLost;
    }
  }
  if (code == kOk && check && report["p50_ratio"].is_number() &&
      report["p50_ratio"].get<double>() > kCheckRatio) {
    spdlog::error("library p50 is {} x the bare p50 (limit {})", report["p50_ratio"].dump(),
                  kCheckRatio);
    code = kCheckFailed;
  }
  report["ok"] = code == kOk;
  WriteLine(json_fd, report);
  return code;
}

}  // namespace tentacle::bench
