// Sliding-window latency statistics for one endpoint.
//
// Samples are kept in a fixed ring (no allocation after construction); percentiles are computed
// on demand over the samples younger than the window, off the hot path (the health thread).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace tentacle::telemetry {

/// Percentile summary of latencies, in microseconds. count == 0 means no sample in the window.
struct LatencySummary {
  std::size_t count = 0;
  double p50_us = 0.0;
  double p99_us = 0.0;
  double max_us = 0.0;
};

/// p50, p99 and max of `values` (reordered). Empty input gives a zero summary.
LatencySummary Summarize(std::vector<double>& values);

/// Returns the q-quantile (q in [0, 1]) of `values` by the nearest-rank method; reorders them.
/// Empty input gives 0.
double Quantile(std::vector<double>& values, double q);

class LatencyWindow {
 public:
  /// `capacity`: most samples kept (older ones are overwritten); `window_ns`: age limit.
  explicit LatencyWindow(std::size_t capacity = 8192, std::int64_t window_ns = 2'000'000'000);

  /// Records one latency observed at `now_ns` (any monotonic or realtime clock, used consistently).
  void Add(std::int64_t now_ns, double latency_us) noexcept;

  /// Percentiles over the samples whose time is in (now_ns - window, now_ns].
  /// Uses an internal scratch buffer; not thread-safe against Add (callers lock).
  LatencySummary Summarize(std::int64_t now_ns);

  /// Copies the latencies in the window into `out` (replacing its content), so that the
  /// percentiles can be computed outside the caller's lock.
  void Collect(std::int64_t now_ns, std::vector<double>& out) const;

  std::size_t capacity() const { return times_ns_.size(); }

 private:
  std::vector<std::int64_t> times_ns_;
  std::vector<double> latencies_us_;
  std::vector<double> scratch_;
  std::size_t next_ = 0;
  std::size_t size_ = 0;
  std::int64_t window_ns_;
};

}  // namespace tentacle::telemetry
