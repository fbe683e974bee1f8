// Ring-buffer latency window with nearest-rank percentiles.
#include "tentacle/telemetry/latency_window.h"

#include <algorithm>
#include <cmath>

namespace tentacle::telemetry {

double Quantile(std::vector<double>& values, double q) {
  if (values.empty()) return 0.0;
  q = std::clamp(q, 0.0, 1.0);
  // Nearest rank: the smallest value with at least q of the samples at or below it.
  auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(values.size())));
  std::size_t index = rank == 0 ? 0 : rank - 1;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(index),
                   values.end());
  return values[index];
}

LatencyWindow::LatencyWindow(std::size_t capacity, std::int64_t window_ns)
    : times_ns_(std::max<std::size_t>(capacity, 1)),
      latencies_us_(std::max<std::size_t>(capacity, 1)),
      window_ns_(window_ns) {
  scratch_.reserve(times_ns_.size());
}

void LatencyWindow::Add(std::int64_t now_ns, double latency_us) noexcept {
  times_ns_[next_] = now_ns;
  latencies_us_[next_] = latency_us;
  next_ = (next_ + 1) % times_ns_.size();
  if (size_ < times_ns_.size()) ++size_;
}

void LatencyWindow::Collect(std::int64_t now_ns, std::vector<double>& out) const {
  out.clear();
  const std::int64_t oldest = now_ns - window_ns_;
  for (std::size_t i = 0; i < size_; ++i) {
    if (times_ns_[i] > oldest && times_ns_[i] <= now_ns) out.push_back(latencies_us_[i]);
  }
}

LatencySummary Summarize(std::vector<double>& values) {
  LatencySummary summary;
  summary.count = values.size();
  if (values.empty()) return summary;
  summary.max_us = *std::max_element(values.begin(), values.end());
  summary.p99_us = Quantile(values, 0.99);
  summary.p50_us = Quantile(values, 0.50);
  return summary;
}

LatencySummary LatencyWindow::Summarize(std::int64_t now_ns) {
  Collect(now_ns, scratch_);
  return telemetry::Summarize(scratch_);
}

}  // namespace tentacle::telemetry
