// The monitor's model of a domain: the latest health report of every process, whether each
// process is alive, stale or gone, and renderings of it as a table or JSON. No DDS here; the
// monitor service feeds it from the health topic.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tentacle/telemetry/endpoint_stats.h"

namespace tentacle::monitor {

using ProcessReport = telemetry::ProcessHealth;

enum class ProcessState {
  kAlive,  ///< reports arrive and its health writer's liveliness holds
  kStale,  ///< no report for more than 2.5 report intervals, liveliness not (yet) lost
  kGone    ///< its health writer lost liveliness (killed, hung) or left the domain
};

const char* StateName(ProcessState state);

struct ProcessEntry {
  ProcessReport report;
  ProcessState state = ProcessState::kAlive;
  std::int64_t last_report_ns = 0;   ///< monotonic time of the last report
  std::int64_t gone_since_ns = 0;    ///< monotonic time it was declared gone
  std::uint64_t publication_id = 0;  ///< health writer that sent the last report
};

class HealthBoard {
 public:
  /// A report arrived at `now_ns` (monotonic) from health writer `publication_id`.
  void OnReport(ProcessReport report, std::uint64_t publication_id, std::int64_t now_ns);
  /// The liveliness of health writer `publication_id` changed at `now_ns`.
  void OnLiveliness(std::uint64_t publication_id, bool alive, std::int64_t now_ns);
  /// Re-evaluates staleness at `now_ns`.
  void Tick(std::int64_t now_ns);

  const std::map<std::string, ProcessEntry>& processes() const { return processes_; }

  /// A snapshot as JSON: {"domain", "processes": [{process, host, pid, state, ..., endpoints}]}.
  nlohmann::json ToJson(int domain, std::int64_t now_ns) const;
  /// The live table, one row per process and endpoint, `width` columns at most.
  std::string ToTable(int domain, std::int64_t now_ns) const;

 private:
  std::map<std::string, ProcessEntry> processes_;
};

}  // namespace tentacle::monitor
