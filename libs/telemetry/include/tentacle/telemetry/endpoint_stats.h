// What the transport measures on every writer and reader, as plain values (no DDS types), so
// the monitor and the tests can work with them without a network.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tentacle::telemetry {

enum class EndpointRole { kWriter, kReader };

/// One endpoint's figures at one report. Latencies are over the sliding window.
struct EndpointSnapshot {
  std::string topic;
  EndpointRole role = EndpointRole::kWriter;
  double deadline_ms = 0.0;
  double rate_hz = 0.0;
  std::uint64_t samples_total = 0;
  double latency_p50_us = 0.0, latency_p99_us = 0.0, latency_max_us = 0.0;
  double chain_latency_p50_us = 0.0, chain_latency_p99_us = 0.0, chain_latency_max_us = 0.0;
  std::uint64_t deadline_missed_total = 0;
  std::uint32_t deadline_missed_last_s = 0;
  std::uint64_t dds_deadline_missed_total = 0;  ///< as counted by Fast DDS's own callbacks
  std::uint64_t samples_lost_total = 0;
  std::uint32_t matched = 0;
  std::uint32_t alive_writers = 0;
  std::uint32_t liveliness_lost_total = 0;
};

/// A latency measured by the service itself, summarised over the window.
struct MetricSnapshot {
  std::string name;
  double p50_us = 0.0, p99_us = 0.0, max_us = 0.0;
  std::uint32_t window_count = 0;
  std::uint64_t total = 0;
};

/// One health report of one process: what the tentacle/health topic carries.
struct ProcessHealth {
  std::string process;
  std::string host;
  std::int64_t pid = 0;
  double uptime_s = 0.0;
  double report_interval_s = 1.0;
  std::vector<EndpointSnapshot> endpoints;
  std::vector<MetricSnapshot> metrics;
  std::string lifecycle;  ///< a hardware service's lifecycle state; empty for the others
};

/// What a reader knows about one received sample, passed to the callback with it.
struct ReceiveInfo {
  std::int64_t receive_time_ns = 0;  ///< CLOCK_REALTIME at reception
  double latency_us = 0.0;           ///< source_time -> receive
  double chain_latency_us = 0.0;     ///< origin_time -> receive
  std::uint64_t lost_before = 0;     ///< samples of this writer lost just before this one
  std::uint64_t publication_id = 0;  ///< stable id of the writer that sent it
};

}  // namespace tentacle::telemetry
