// The live monitor as a test reads it: `tentacle-monitor --json` started as a child process, its
// snapshots (one JSON object per line) parsed, and lookups of a process or an endpoint in one.
#pragma once

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "process.h"

namespace tentacle::testing {

/// The endpoint (topic, role "writer"/"reader") of `process` in a monitor snapshot, or nullptr.
const nlohmann::json* FindEndpoint(const nlohmann::json& snapshot, const std::string& process,
                                   const std::string& topic, const std::string& role);
/// The entry of `process` in a monitor snapshot, or nullptr.
const nlohmann::json* FindProcess(const nlohmann::json& snapshot, const std::string& process);

class MonitorStream {
 public:
  /// `tentacle-monitor --domain DOMAIN --json --interval-ms 50`, run directly.
  explicit MonitorStream(const std::string& domain);
  /// The monitor started by another command (e.g. inside a network namespace): `command` is the
  /// executable, `args` its arguments up to and including the monitor's own.
  MonitorStream(std::string command, std::vector<std::string> args,
                std::vector<std::string> env = {});

  /// The newest snapshot printed so far (older pending ones are skipped).
  std::optional<nlohmann::json> Latest();
  /// The next snapshot for which `predicate` holds, within `timeout`.
  std::optional<nlohmann::json> WaitFor(const std::function<bool(const nlohmann::json&)>& predicate,
                                        std::chrono::milliseconds timeout);

 private:
  ChildProcess process_;
};

}  // namespace tentacle::testing
