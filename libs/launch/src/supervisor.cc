// Supervision with one merged output pipe per child (tentacle::process), polled from one thread.
#include "tentacle/launch/supervisor.h"

#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "tentacle/config/launch.pb.h"
#include "tentacle/process/child.h"

namespace tentacle::launch {

struct Supervisor::Child {
  ServiceSpec spec;
  std::unique_ptr<process::Child> process;  // while started and not yet reaped
  pid_t pid = -1;
  int restarts = 0;
  bool ready = false;
  bool finished = false;  // exited for good
  process::ExitStatus last_status;
  std::chrono::steady_clock::time_point restart_at{};
  bool restart_pending = false;
};

std::string Expand(const std::string& text, const Variables& variables) {
  std::string out;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t start = text.find("${", pos);
    if (start == std::string::npos) {
      out += text.substr(pos);
      break;
    }
    // The matching brace: a default may itself hold ${...}.
    std::size_t end = start + 2;
    for (int depth = 1; end < text.size(); ++end) {
      if (text.compare(end, 2, "${") == 0) {
        ++depth;
        ++end;
      } else if (text[end] == '}' && --depth == 0) {
        break;
      }
    }
    if (end >= text.size()) throw std::invalid_argument("unterminated ${ in '" + text + "'");
    out += text.substr(pos, start - pos);
    std::string name = text.substr(start + 2, end - start - 2);
    // ${NAME:-default}: the default when NAME is not set.
    std::string fallback;
    bool has_fallback = false;
    if (auto sep = name.find(":-"); sep != std::string::npos) {
      fallback = name.substr(sep + 2);
      name = name.substr(0, sep);
      has_fallback = true;
    }
    auto it = variables.find(name);
    if (it == variables.end() && !has_fallback) {
      throw std::invalid_argument("unknown variable ${" + name + "} in '" + text + "'");
    }
    out += it != variables.end() ? it->second : Expand(fallback, variables);
    pos = end + 1;
  }
  return out;
}

namespace {

bool Executable(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(path.c_str(), X_OK) == 0;
}

std::string FindExecutable(const std::string& command, const std::string& bin_dir) {
  if (command.find('/') != std::string::npos) return Executable(command) ? command : "";
  if (!bin_dir.empty() && Executable(bin_dir + "/" + command)) return bin_dir + "/" + command;
  const char* path_env = std::getenv("PATH");
  std::stringstream path(path_env != nullptr ? path_env : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(path, dir, ':')) {
    if (!dir.empty() && Executable(dir + "/" + command)) return dir + "/" + command;
  }
  return "";
}

Restart RestartOf(int value) {
  switch (value) {
    case config::LaunchService::NEVER:
      return Restart::kNever;
    case config::LaunchService::ALWAYS:
      return Restart::kAlways;
    default:
      return Restart::kOnFailure;
  }
}

}  // namespace

std::vector<ServiceSpec> ResolveServices(const config::LaunchManifest& manifest,
                                         const std::string& host, const std::string& bin_dir,
                                         const Variables& variables) {
  std::vector<ServiceSpec> services;
  std::set<std::string> names;
  int sessions = 0;
  for (const auto& entry : manifest.services()) {
    const std::string label = entry.name().empty() ? "(unnamed)" : entry.name();
    if (entry.name().empty()) throw std::invalid_argument("a service has no name");
    if (!names.insert(entry.name()).second) {
      throw std::invalid_argument("service name '" + entry.name() + "' is used twice");
    }
    if (!host.empty() && entry.host() != host) continue;
    if (entry.command().empty()) throw std::invalid_argument(label + ": no command");
    ServiceSpec spec;
    spec.name = entry.name();
    spec.path = FindExecutable(entry.command(), bin_dir);
    if (spec.path.empty()) {
      throw std::invalid_argument(label + ": executable '" + entry.command() + "' not found in " +
                                  bin_dir + " or PATH");
    }
    for (const auto& arg : entry.args()) spec.args.push_back(Expand(arg, variables));
    for (const auto& env : manifest.env()) spec.env.push_back(Expand(env, variables));
    for (const auto& env : entry.env()) {
      if (env.find('=') == std::string::npos) {
        throw std::invalid_argument(label + ": env entry '" + env + "' is not NAME=value");
      }
      spec.env.push_back(Expand(env, variables));
    }
    if (!manifest.security().empty()) {
      const char* given = std::getenv("TENTACLE_SECURITY");
      std::string dir = Expand(manifest.security(), variables);
      if ((given == nullptr || *given == '\0') && !dir.empty()) {
        const auto at = variables.find("MANIFEST_DIR");
        if (std::filesystem::path(dir).is_relative() && at != variables.end()) {
          dir = (std::filesystem::path(at->second) / dir).lexically_normal().string();
        }
        spec.env.push_back("TENTACLE_SECURITY=" + dir);
      }
    }
    if (!(entry.has_realtime() ? entry.realtime() : manifest.realtime())) {
      spec.env.push_back("TENTACLE_REALTIME=off");
    }
    spec.restart = RestartOf(entry.restart());
    spec.max_restarts = static_cast<int>(entry.max_restarts());
    spec.restart_delay_s = entry.restart_delay_s();
    spec.ready_pattern = entry.ready_pattern();
    spec.ready_timeout_s = entry.ready_timeout_s();
    spec.session = entry.session();
    spec.essential = entry.essential();
    spec.stop_timeout_s = entry.stop_timeout_s();
    if (spec.session) ++sessions;
    services.push_back(std::move(spec));
  }
  if (sessions > 1) throw std::invalid_argument("more than one service is marked session");
  return services;
}

Supervisor::Supervisor(std::vector<ServiceSpec> services,
                       std::function<void(const std::string&)> sink)
    : sink_(std::move(sink)) {
  for (auto& spec : services) {
    name_width_ = std::max(name_width_, spec.name.size());
    auto child = std::make_unique<Child>();
    child->spec = std::move(spec);
    children_.push_back(std::move(child));
  }
}

Supervisor::~Supervisor() { StopAll(); }

void Supervisor::Log(const std::string& line) {
  sink_(std::string("launch") + std::string(name_width_ - 6, ' ') + " | " + line);
}

void Supervisor::Start(Child& child) {
  process::SpawnOptions options;
  options.path = child.spec.path;
  options.args = child.spec.args;
  options.env = child.spec.env;
  options.stdout_to = process::Output::kPipe;
  options.stderr_to = process::Output::kStdout;  // one merged, prefixed stream per service
  options.nonblocking_stdout = true;
  // Own process group: a Ctrl-C in the terminal reaches the launcher, which stops the services
  // in order; the services die with the launcher if it is killed.
  options.own_process_group = true;
  options.parent_death_signal = SIGTERM;
  child.process = std::make_unique<process::Child>(options);
  child.pid = child.process->pid();
  child.ready = child.spec.ready_pattern.empty();
  Log("started " + child.spec.name + " (pid " + std::to_string(child.pid) + ")");
}

void Supervisor::Pump(int timeout_ms) {
  std::vector<pollfd> fds;
  std::vector<Child*> owners;
  for (auto& child : children_) {
    if (child->process && child->process->stdout_fd() >= 0) {
      fds.push_back({child->process->stdout_fd(), POLLIN, 0});
      owners.push_back(child.get());
    }
  }
  if (fds.empty()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
    return;
  }
  if (::poll(fds.data(), fds.size(), timeout_ms) <= 0) return;
  for (std::size_t i = 0; i < fds.size(); ++i) {
    if ((fds[i].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
    Child& child = *owners[i];
    const std::string prefix =
        child.spec.name + std::string(name_width_ - child.spec.name.size(), ' ') + " | ";
    const auto on_line = [&](std::string_view line) {
      if (!child.ready && line.find(child.spec.ready_pattern) != std::string_view::npos) {
        child.ready = true;
      }
      sink_(prefix + std::string(line));
    };
    while (child.process->ReadStdout(on_line) == process::Child::ReadResult::kLines) {
    }
  }
}

void Supervisor::Reap() {
  for (auto& child : children_) {
    if (child->pid <= 0) continue;
    const auto status = child->process->Poll();
    if (!status) continue;
    Pump(0);  // collect its last words
    child->pid = -1;
    child->last_status = *status;
    const bool failed = !status->success();
    const bool may_restart = !child->spec.session && child->restarts < child->spec.max_restarts &&
                             (child->spec.restart == Restart::kAlways ||
                              (child->spec.restart == Restart::kOnFailure && failed));
    if (may_restart) {
      ++child->restarts;
      child->restart_pending = true;
      child->restart_at =
          std::chrono::steady_clock::now() +
          std::chrono::milliseconds(static_cast<int>(child->spec.restart_delay_s * 1000));
      Log(child->spec.name + " " + status->Text() + "; restarting (" +
          std::to_string(child->restarts) + "/" + std::to_string(child->spec.max_restarts) + ")");
    } else {
      child->finished = true;
      Log(child->spec.name + " " + status->Text());
    }
  }
}

void Supervisor::StopAll() {
  // Reverse start order: drivers of hardware stop before what feeds them disappears.
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
    Child& child = **it;
    if (child.pid <= 0) continue;
    child.process->Signal(SIGCONT);  // a stopped process cannot act on SIGTERM
    child.process->Signal(SIGTERM);
    const auto deadline =
        std::chrono::steady_clock::now() +
        std::chrono::milliseconds(static_cast<int>(child.spec.stop_timeout_s * 1000));
    std::optional<process::ExitStatus> status;
    while (!(status = child.process->Poll())) {
      if (std::chrono::steady_clock::now() >= deadline) {
        Log(child.spec.name + " did not stop within " + std::to_string(child.spec.stop_timeout_s) +
            " s; killing it");
        status = child.process->Stop(std::chrono::milliseconds(0));
        break;
      }
      Pump(20);
    }
    Pump(0);
    Log("stopped " + child.spec.name + " (" + status->Text() + ")");
    child.pid = -1;
    child.finished = true;
  }
}

Outcome Supervisor::Run(const std::function<bool()>& stop_requested) {
  Outcome outcome;
  // Start in order, each after the previous one is ready.
  for (auto& child : children_) {
    if (stop_requested()) break;
    Start(*child);
    const auto deadline =
        std::chrono::steady_clock::now() +
        std::chrono::milliseconds(static_cast<int>(child->spec.ready_timeout_s * 1000));
    while (!child->ready) {
      Pump(20);
      Reap();
      if (child->pid <= 0 || stop_requested() || std::chrono::steady_clock::now() >= deadline) {
        outcome.exit_code = stop_requested() ? 130 : 1;
        outcome.reason =
            stop_requested()
                ? "stop requested"
                : child->spec.name +
                      (child->pid <= 0
                           ? " exited before it was ready"
                           : " did not get ready (no '" + child->spec.ready_pattern + "' within " +
                                 std::to_string(static_cast<int>(child->spec.ready_timeout_s)) +
                                 " s)");
        Log(outcome.reason + "; stopping");
        StopAll();
        return outcome;
      }
    }
  }
  while (true) {
    Pump(50);
    Reap();
    if (stop_requested()) {
      outcome.exit_code = 130;
      outcome.reason = "stop requested";
      break;
    }
    bool done = false;
    for (auto& child : children_) {
      if (child->restart_pending && std::chrono::steady_clock::now() >= child->restart_at) {
        child->restart_pending = false;
        Start(*child);
      }
      if (child->finished && child->spec.session) {
        outcome.exit_code = child->last_status.ShellCode();
        outcome.reason = "session " + child->spec.name + " " + child->last_status.Text();
        done = true;
      } else if (child->finished && child->spec.essential) {
        outcome.exit_code = 1;
        outcome.reason = "essential service " + child->spec.name + " " + child->last_status.Text();
        done = true;
      }
    }
    if (done) break;
    bool any_alive = false;
    for (auto& child : children_) any_alive |= child->pid > 0 || child->restart_pending;
    if (!any_alive) {
      outcome.reason = "every service has ended";
      break;
    }
  }
  Log(outcome.reason + "; stopping");
  StopAll();
  return outcome;
}

pid_t Supervisor::pid_of(const std::string& name) const {
  for (auto& child : children_) {
    if (child->spec.name == name) return child->pid;
  }
  return -1;
}

int Supervisor::restarts_of(const std::string& name) const {
  for (auto& child : children_) {
    if (child->spec.name == name) return child->restarts;
  }
  return -1;
}

}  // namespace tentacle::launch
