#include "monitor_stream.h"

#include <utility>

namespace tentacle::testing {

using nlohmann::json;

const json* FindEndpoint(const json& snapshot, const std::string& process, const std::string& topic,
                         const std::string& role) {
  const json* p = FindProcess(snapshot, process);
  if (p == nullptr || !p->contains("endpoints")) return nullptr;
  for (const auto& e : (*p)["endpoints"]) {
    if (e["topic"] == topic && e["role"] == role) return &e;
  }
  return nullptr;
}

const json* FindProcess(const json& snapshot, const std::string& process) {
  if (!snapshot.contains("processes")) return nullptr;
  for (const auto& p : snapshot["processes"]) {
    if (p["process"] == process) return &p;
  }
  return nullptr;
}

MonitorStream::MonitorStream(const std::string& domain)
    : process_(BinPath("tentacle-monitor"),
               {"--domain", domain, "--json", "--interval-ms", "50", "--log-level", "warn"}) {}

MonitorStream::MonitorStream(std::string command, std::vector<std::string> args,
                             std::vector<std::string> env)
    : process_(std::move(command), std::move(args), std::move(env)) {}

std::optional<json> MonitorStream::Latest() {
  auto line = process_.DrainToLatest();
  if (!line) line = process_.NextLine(std::chrono::milliseconds(2000));
  if (!line) return std::nullopt;
  json snapshot = json::parse(*line, nullptr, false);
  if (snapshot.is_discarded()) return std::nullopt;
  return snapshot;
}

std::optional<json> MonitorStream::WaitFor(const std::function<bool(const json&)>& predicate,
                                           std::chrono::milliseconds timeout) {
  std::optional<json> found;
  process_.WaitForLine(
      [&](const std::string& line) {
        json snapshot = json::parse(line, nullptr, false);
        if (snapshot.is_discarded() || !predicate(snapshot)) return false;
        found = std::move(snapshot);
        return true;
      },
      timeout);
  return found;
}

}  // namespace tentacle::testing
