// fork/exec supervision with one merged output pipe per child, polled from one thread.
#include "tentacle/launch/supervisor.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "tentacle/config/launch.pb.h"

namespace tentacle::launch {

struct Supervisor::Child {
  ServiceSpec spec;
  pid_t pid = -1;
  int fd = -1;
  std::string partial;
  int restarts = 0;
  bool ready = false;
  bool finished = false;  // exited for good
  int last_status = 0;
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
    case config::LaunchService::NEVER: return Restart::kNever;
    case config::LaunchService::ALWAYS: return Restart::kAlways;
    default: return Restart::kOnFailure;
  }
}

std::string StatusText(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    return std::string("was killed by signal ") + strsignal(WTERMSIG(status));
  }
  return "ended";
}

int ExitCodeOf(int status) {
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 1;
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
      throw std::invalid_argument(label + ": executable '" + entry.command() +
                                  "' not found in " + bin_dir + " or PATH");
    }
    for (const auto& arg : entry.args()) spec.args.push_back(Expand(arg, variables));
    for (const auto& env : manifest.env()) spec.env.push_back(Expand(env, variables));
    for (const auto& env : entry.env()) {
      if (env.find('=') == std::string::npos) {
        throw std::invalid_argument(label + ": env entry '" + env + "' is not NAME=value");
      }
      spec.env.push_back(Expand(env, variables));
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

Supervisor::~Supervisor() {
  StopAll();
  for (auto& child : children_) {
    if (child->fd >= 0) ::close(child->fd);
  }
}

void Supervisor::Log(const std::string& line) {
  sink_(std::string("launch") + std::string(name_width_ - 6, ' ') + " | " + line);
}

void Supervisor::Start(Child& child) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe2 failed");
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    // Own process group: a Ctrl-C in the terminal reaches the launcher, which stops the services
    // in order; the services die with the launcher if it is killed.
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    sigset_t none;
    sigemptyset(&none);
    sigprocmask(SIG_SETMASK, &none, nullptr);
    for (const auto& entry : child.spec.env) putenv(const_cast<char*>(entry.c_str()));
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(child.spec.path.c_str()));
    for (auto& arg : child.spec.args) argv.push_back(const_cast<char*>(arg.c_str()));
    argv.push_back(nullptr);
    execv(child.spec.path.c_str(), argv.data());
    std::fprintf(stderr, "exec %s: %s\n", child.spec.path.c_str(), std::strerror(errno));
    _exit(127);
  }
  ::close(fds[1]);
  if (child.fd >= 0) ::close(child.fd);
  child.fd = fds[0];
  fcntl(child.fd, F_SETFL, O_NONBLOCK);
  child.pid = pid;
  child.partial.clear();
  child.ready = child.spec.ready_pattern.empty();
  Log("started " + child.spec.name + " (pid " + std::to_string(pid) + ")");
}

void Supervisor::Pump(int timeout_ms) {
  std::vector<pollfd> fds;
  std::vector<Child*> owners;
  for (auto& child : children_) {
    if (child->fd >= 0) {
      fds.push_back({child->fd, POLLIN, 0});
      owners.push_back(child.get());
    }
  }
  if (fds.empty()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
    return;
  }
  if (::poll(fds.data(), fds.size(), timeout_ms) <= 0) return;
  char buffer[4096];
  for (std::size_t i = 0; i < fds.size(); ++i) {
    if ((fds[i].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
    Child& child = *owners[i];
    while (true) {
      const ssize_t n = ::read(child.fd, buffer, sizeof(buffer));
      if (n > 0) {
        child.partial.append(buffer, static_cast<std::size_t>(n));
        continue;
      }
      if (n == 0) {
        ::close(child.fd);
        child.fd = -1;
      }
      break;
    }
    std::size_t start = 0;
    for (std::size_t nl; (nl = child.partial.find('\n', start)) != std::string::npos;
         start = nl + 1) {
      const std::string line = child.partial.substr(start, nl - start);
      if (!child.ready && line.find(child.spec.ready_pattern) != std::string::npos) {
        child.ready = true;
      }
      sink_(child.spec.name + std::string(name_width_ - child.spec.name.size(), ' ') + " | " +
            line);
    }
    child.partial.erase(0, start);
    if (child.fd < 0 && !child.partial.empty()) {
      sink_(child.spec.name + std::string(name_width_ - child.spec.name.size(), ' ') + " | " +
            child.partial);
      child.partial.clear();
    }
  }
}

void Supervisor::Reap() {
  for (auto& child : children_) {
    if (child->pid <= 0) continue;
    int status = 0;
    if (waitpid(child->pid, &status, WNOHANG) != child->pid) continue;
    Pump(0);  // collect its last words
    child->pid = -1;
    child->last_status = status;
    const bool failed = !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    const bool may_restart =
        !child->spec.session && child->restarts < child->spec.max_restarts &&
        (child->spec.restart == Restart::kAlways ||
         (child->spec.restart == Restart::kOnFailure && failed));
    if (may_restart) {
      ++child->restarts;
      child->restart_pending = true;
      child->restart_at = std::chrono::steady_clock::now() +
                          std::chrono::milliseconds(
                              static_cast<int>(child->spec.restart_delay_s * 1000));
      Log(child->spec.name + " " + StatusText(status) + "; restarting (" +
          std::to_string(child->restarts) + "/" + std::to_string(child->spec.max_restarts) + ")");
    } else {
      child->finished = true;
      Log(child->spec.name + " " + StatusText(status));
    }
  }
}

void Supervisor::StopAll() {
  // Reverse start order: drivers of hardware stop before what feeds them disappears.
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
    Child& child = **it;
    if (child.pid <= 0) continue;
    kill(child.pid, SIGCONT);
    kill(child.pid, SIGTERM);
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::milliseconds(static_cast<int>(child.spec.stop_timeout_s *
                                                                     1000));
    int status = 0;
    while (waitpid(child.pid, &status, WNOHANG) != child.pid) {
      if (std::chrono::steady_clock::now() >= deadline) {
        Log(child.spec.name + " did not stop within " +
            std::to_string(child.spec.stop_timeout_s) + " s; killing it");
        kill(child.pid, SIGKILL);
        waitpid(child.pid, &status, 0);
        break;
      }
      Pump(20);
    }
    Pump(0);
    Log("stopped " + child.spec.name + " (" + StatusText(status) + ")");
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
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::milliseconds(static_cast<int>(child->spec.ready_timeout_s *
                                                                     1000));
    while (!child->ready) {
      Pump(20);
      Reap();
      if (child->pid <= 0 || stop_requested() ||
          std::chrono::steady_clock::now() >= deadline) {
        outcome.exit_code = stop_requested() ? 130 : 1;
        outcome.reason = stop_requested()
                             ? "stop requested"
                             : child->spec.name + (child->pid <= 0 ? " exited before it was ready"
                                                                   : " did not get ready (no '" +
                                                                         child->spec.ready_pattern +
                                                                         "' within " +
                                                                         std::to_string(static_cast<int>(
                                                                             child->spec.ready_timeout_s)) +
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
        outcome.exit_code = ExitCodeOf(child->last_status);
        outcome.reason = "session " + child->spec.name + " " + StatusText(child->last_status);
        done = true;
      } else if (child->finished && child->spec.essential) {
        outcome.exit_code = 1;
        outcome.reason = "essential service " + child->spec.name + " " +
                         StatusText(child->last_status);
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
