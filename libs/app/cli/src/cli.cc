// --log-level, --help, --version, the log format and the real-time set-up of every executable.
#include "tentacle/app/cli.h"

#include <algorithm>
#include <cstdio>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "tentacle/app/realtime.h"

namespace tentacle::app {

Cli::Cli(std::string program, std::string summary)
    : program_(std::move(program)), summary_(std::move(summary)) {
  name_ = program_.rfind("tentacle-", 0) == 0 ? program_.substr(9) : program_;
  flags_.AddString("log-level", "trace | debug | info | warn | error | off", &log_level_);
  flags_.AddBool("help", "print this help and exit", &help_);
  flags_.AddBool("version", "print the version and exit", &version_);
}

Cli::~Cli() = default;

std::optional<int> Cli::Parse(int argc, const char* const* argv) {
  const std::string error = flags_.Parse(argc, argv);
  if (!error.empty()) return UsageError(error);
  if (help_) {
    std::printf("%s", flags_.Usage(program_, summary_).c_str());
    return 0;
  }
  if (version_) {
    std::printf("%s %s\n", program_.c_str(), Version().c_str());
    return 0;
  }
  if (const std::string problem = CheckLogLevel(log_level_); !problem.empty()) {
    return UsageError(problem);
  }
  InitLogging(name_, log_level_);
  if (realtime_) {
    if (const std::string problem = CheckRealtimePriority(rt_priority_); !problem.empty()) {
      spdlog::error("{}", problem);
      return kExitUsage;
    }
    // Before any other thread: every thread started from here on inherits it.
    EnterProcessRealtime(realtime_loop_ && rt_priority_ > 0
                             ? std::max(1, rt_priority_ - kTransportBelowLoop)
                             : rt_priority_,
                         program_);
  }
  return std::nullopt;
}

int Cli::UsageError(const std::string& error) const {
  std::fprintf(stderr, "%s: %s\n", program_.c_str(), error.c_str());
  return kExitUsage;
}

void Cli::UseRealtime(int default_priority, bool has_loop) {
  realtime_ = true;
  realtime_loop_ = has_loop;
  rt_priority_ = default_priority;
  AddRealtimeFlag(flags_, &rt_priority_);
}

void Cli::EnterLoopRealtime(const std::string& loop) const {
  if (realtime_) EnterRealtime(rt_priority_, loop);
}

void InitLogging(const std::string& name, const std::string& level) {
  spdlog::drop(name);  // a second set-up in one process (tests) replaces the first
  auto logger = spdlog::stderr_color_mt(name);
  // One format everywhere: time, process, level, message.
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %n %^%l%$: %v");
  logger->set_level(spdlog::level::from_str(level));
  spdlog::set_default_logger(logger);
}

std::string CheckLogLevel(const std::string& level) {
  if (spdlog::level::from_str(level) == spdlog::level::off && level != "off") {
    return "--log-level: '" + level + "' is not a log level";
  }
  return {};
}

std::string Version() { return TENTACLE_VERSION; }

}  // namespace tentacle::app
