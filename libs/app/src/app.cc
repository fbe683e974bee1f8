// Flags, logging and signals shared by every executable.
#include "tentacle/app/app.h"

#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <sstream>
#include <thread>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "tentacle/app/realtime.h"

namespace tentacle::app {

namespace {

// Never destroyed: the detached signal thread may still use them while the program's static
// objects are destroyed at exit (ThreadSanitizer saw the condition variable destroyed after a
// notify of that thread's).
std::mutex& g_stop_mutex = *new std::mutex;
std::condition_variable& g_stop_cv = *new std::condition_variable;
std::atomic<bool> g_stop{false};
std::once_flag g_signal_once;

void StartSignalThread() {
  std::call_once(g_signal_once, [] {
    // Block SIGINT/SIGTERM in this thread (and every thread started after it); one thread waits
    // for them, so no handler runs in the middle of a DDS call.
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread([set] {
      int signal_number = 0;
      while (sigwait(&set, &signal_number) == 0) {
        if (signal_number == SIGINT || signal_number == SIGTERM) {
          {
            std::lock_guard<std::mutex> lock(g_stop_mutex);
            if (g_stop.exchange(true)) {
              // Second signal: the user insists.
              std::_Exit(128 + signal_number);
            }
          }
          g_stop_cv.notify_all();
        }
      }
    }).detach();
  });
}

}  // namespace

void Flags::AddString(const std::string& name, const std::string& help, std::string* target) {
  flags_.push_back({name, help, "TEXT",
                    [target](const std::string& v) {
                      *target = v;
                      return std::string();
                    },
                    *target});
}

void Flags::AddInt(const std::string& name, const std::string& help, int* target) {
  flags_.push_back({name, help, "N",
                    [target, name](const std::string& v) {
                      char* end = nullptr;
                      errno = 0;
                      long value = std::strtol(v.c_str(), &end, 10);
                      if (v.empty() || *end != '\0' || errno != 0 || value < INT32_MIN ||
                          value > INT32_MAX) {
                        return "--" + name + ": '" + v + "' is not an integer";
                      }
                      *target = static_cast<int>(value);
                      return std::string();
                    },
                    std::to_string(*target)});
}

void Flags::AddDouble(const std::string& name, const std::string& help, double* target) {
  std::ostringstream def;
  def << *target;
  flags_.push_back({name, help, "X",
                    [target, name](const std::string& v) {
                      char* end = nullptr;
                      double value = std::strtod(v.c_str(), &end);
                      if (v.empty() || *end != '\0' || !std::isfinite(value)) {
                        return "--" + name + ": '" + v + "' is not a finite number";
                      }
                      *target = value;
                      return std::string();
                    },
                    def.str()});
}

void Flags::AddBool(const std::string& name, const std::string& help, bool* target) {
  flags_.push_back({name, help, "",
                    [target](const std::string&) {
                      *target = true;
                      return std::string();
                    },
                    ""});
}

void Flags::AllowPositional(const std::string& name, const std::string& help,
                            std::vector<std::string>* target) {
  positional_name_ = name;
  positional_help_ = help;
  positional_ = target;
}

std::string Flags::Parse(int argc, const char* const* argv) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0 || arg == "--") {
      if (positional_ != nullptr) {
        positional_->push_back(arg);
        continue;
      }
      return "unexpected argument '" + arg + "'";
    }
    std::string name = arg.substr(2);
    std::string value;
    bool has_value = false;
    if (auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_value = true;
    }
    const Flag* flag = nullptr;
    for (const auto& f : flags_) {
      if (f.name == name) flag = &f;
    }
    if (flag == nullptr) return "unknown flag '--" + name + "' (see --help)";
    if (flag->kind.empty()) {
      if (has_value) return "--" + name + " takes no value";
    } else if (!has_value) {
      if (i + 1 >= argc) return "--" + name + " needs a value";
      value = argv[++i];
    }
    std::string error = flag->set(value);
    if (!error.empty()) return error;
  }
  return {};
}

std::string Flags::Usage(const std::string& program, const std::string& summary) const {
  std::ostringstream out;
  out << "Usage: " << program << " [flags]";
  if (positional_ != nullptr) out << " " << positional_name_;
  out << "\n\n" << summary << "\n\nFlags:\n";
  for (const auto& f : flags_) {
    std::string left = "  --" + f.name + (f.kind.empty() ? "" : " " + f.kind);
    out << left;
    for (std::size_t i = left.size(); i < 28; ++i) out << ' ';
    out << ' ' << f.help;
    if (!f.kind.empty() && !f.default_text.empty()) out << " (default: " << f.default_text << ")";
    out << "\n";
  }
  if (positional_ != nullptr) out << "\n  " << positional_name_ << ": " << positional_help_ << "\n";
  return out.str();
}

App::App(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {
  name_ = program_.rfind("tentacle-", 0) == 0 ? program_.substr(9) : program_;
  flags_.AddString("name", "process name on the domain (source id of its samples)", &name_);
  flags_.AddInt("domain", "DDS domain id, 0..232 (default: $TENTACLE_DOMAIN or 0)", &domain_);
  flags_.AddString("transport",
                   "local | shm | loopback | udp (default: $TENTACLE_TRANSPORT or local)",
                   &transport_);
  flags_.AddString("qos-profiles",
                   "Fast DDS XML profiles (default: $FASTRTPS_DEFAULT_PROFILES_FILE)", &profiles_);
  flags_.AddString("config", "configuration file (Protobuf text format)", &config_);
  flags_.AddString("log-level", "trace | debug | info | warn | error | off", &log_level_);
  flags_.AddBool("help", "print this help and exit", &help_);
  flags_.AddBool("version", "print the version and exit", &version_);
}

App::~App() = default;

std::optional<int> App::Parse(int argc, const char* const* argv) {
  std::string error = flags_.Parse(argc, argv);
  if (!error.empty()) {
    std::fprintf(stderr, "%s: %s\n", program_.c_str(), error.c_str());
    return 2;
  }
  if (help_) {
    std::printf("%s", flags_.Usage(program_, summary_).c_str());
    return 0;
  }
  if (version_) {
    std::printf("%s %s\n", program_.c_str(), Version().c_str());
    return 0;
  }
  const auto level = spdlog::level::from_str(log_level_);
  if (level == spdlog::level::off && log_level_ != "off") {
    std::fprintf(stderr, "%s: --log-level: '%s' is not a log level\n", program_.c_str(),
                 log_level_.c_str());
    return 2;
  }
  InitLogging(name_, log_level_);
  if (realtime_) {
    if (const std::string problem = CheckRealtimePriority(rt_priority_); !problem.empty()) {
      spdlog::error("{}", problem);
      return 2;
    }
    // Before the signal thread and the node: every thread started from here on inherits it.
    EnterProcessRealtime(realtime_loop_ && rt_priority_ > 0
                             ? std::max(1, rt_priority_ - kTransportBelowLoop)
                             : rt_priority_,
                         program_);
  }
  StartSignalThread();
  return std::nullopt;
}

void App::UseRealtime(int default_priority, bool has_loop) {
  realtime_ = true;
  realtime_loop_ = has_loop;
  rt_priority_ = default_priority;
  AddRealtimeFlag(flags_, &rt_priority_);
}

void App::EnterLoopRealtime(const std::string& loop) const {
  if (realtime_) EnterRealtime(rt_priority_, loop);
}

transport::NodeOptions App::NodeOptions() const {
  transport::NodeOptions options;
  options.name = name_;
  options.domain_id = domain_;
  options.transport = transport_;
  options.profiles_file = profiles_;
  return options;
}

bool App::StopRequested() const { return g_stop.load(); }

bool App::WaitFor(std::chrono::nanoseconds timeout) const {
  std::unique_lock<std::mutex> lock(g_stop_mutex);
  return g_stop_cv.wait_for(lock, timeout, [] { return g_stop.load(); });
}

void App::RequestStop() {
  {
    std::lock_guard<std::mutex> lock(g_stop_mutex);
    g_stop = true;
  }
  g_stop_cv.notify_all();
}

void InitLogging(const std::string& name, const std::string& level) {
  auto logger = spdlog::stderr_color_mt(name);
  // One format everywhere: time, process, level, message.
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %n %^%l%$: %v");
  logger->set_level(spdlog::level::from_str(level));
  spdlog::set_default_logger(logger);
}

std::string Version() { return TENTACLE_VERSION; }

}  // namespace tentacle::app
