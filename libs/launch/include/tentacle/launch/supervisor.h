// Supervision of a rig's processes for tentacle-launch: start them in order (waiting for a
// service's ready line when it has one), prefix their output with their name, restart crashed
// ones per policy, end the session when the session service exits, and stop everything in
// reverse order (SIGTERM, then SIGKILL) on request.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace tentacle::config {
class LaunchManifest;
}

namespace tentacle::launch {

enum class Restart { kNever, kOnFailure, kAlways };

struct ServiceSpec {
  std::string name;
  std::string path;               ///< resolved executable
  std::vector<std::string> args;  ///< expanded
  std::vector<std::string> env;   ///< NAME=value
  Restart restart = Restart::kOnFailure;
  int max_restarts = 3;
  double restart_delay_s = 0.5;
  std::string ready_pattern;
  double ready_timeout_s = 10.0;
  bool session = false;
  bool essential = false;
  double stop_timeout_s = 3.0;
};

/// Variables expanded in arguments and environment values: ${NAME}.
using Variables = std::map<std::string, std::string>;

/// Expands ${NAME} in `text`; an unknown variable is an error naming it.
std::string Expand(const std::string& text, const Variables& variables);

/// The services of `manifest` that run on `host` ("" = all), validated and expanded: names
/// unique and non-empty, executables found (next to `bin_dir` first, then PATH), at most one
/// session. Throws std::invalid_argument naming the service and the problem.
std::vector<ServiceSpec> ResolveServices(const config::LaunchManifest& manifest,
                                         const std::string& host, const std::string& bin_dir,
                                         const Variables& variables);

/// How the session ended.
struct Outcome {
  int exit_code = 0;
  std::string reason;
};

class Supervisor {
 public:
  /// `sink` receives every output line, already prefixed ("control    | ..."), and the
  /// supervisor's own lines ("launch     | ...").
  Supervisor(std::vector<ServiceSpec> services, std::function<void(const std::string&)> sink);
  ~Supervisor();

  /// Runs until the session service exits, an essential service dies, a service does not get
  /// ready, or `stop_requested()` turns true (checked every 50 ms). Stops everything before it
  /// returns.
  Outcome Run(const std::function<bool()>& stop_requested);

  /// Process id of a running service (-1 when not running), for tests and tools.
  pid_t pid_of(const std::string& name) const;
  int restarts_of(const std::string& name) const;

 private:
  struct Child;
  void Start(Child& child);
  void Pump(int timeout_ms);
  void Reap();
  void StopAll();
  void Log(const std::string& line);

  std::vector<std::unique_ptr<Child>> children_;
  std::function<void(const std::string&)> sink_;
  std::size_t name_width_ = 8;
};

}  // namespace tentacle::launch
