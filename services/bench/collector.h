// What the subscriber process measures on one path: the latency of every sample and the
// sequence accounting behind the lost and out-of-order counts.
#pragma once

#include <algorithm>
#include <cstdint>
#include <mutex>
#include <vector>

#include "bench.h"
#include "tentacle/telemetry/latency_window.h"

namespace tentacle::bench {

// Latencies and sequence accounting of one path. Samples numbered 0 are warm-up and ignored.
class Collector {
 public:
  explicit Collector(std::size_t expected) { latencies_us_.reserve(expected + 16); }

  void Add(std::uint32_t sequence, std::int64_t source_time_ns, std::int64_t receive_time_ns) {
    if (sequence == 0) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (sequence <= last_) {
      ++out_of_order_;  // reliable delivery is in order: this would be a transport bug
      return;
    }
    last_ = sequence;
    latencies_us_.push_back(static_cast<double>(receive_time_ns - source_time_ns) / 1e3);
  }

  std::uint32_t last() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_;
  }

  json Result(std::uint64_t sent) const {
    std::vector<double> values;
    json result;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      values = latencies_us_;
      result["out_of_order"] = out_of_order_;
    }
    const std::uint64_t received = values.size();
    result["samples"] = received;
    result["lost"] = sent > received ? sent - received : 0;
    if (values.empty()) {
      result["p50_us"] = nullptr;
      result["p99_us"] = nullptr;
      result["max_us"] = nullptr;
    } else {
      result["max_us"] = Round(*std::max_element(values.begin(), values.end()), 10.0);
      result["p50_us"] = Round(tentacle::telemetry::Quantile(values, 0.50), 10.0);
      result["p99_us"] = Round(tentacle::telemetry::Quantile(values, 0.99), 10.0);
    }
    return result;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<double> latencies_us_;
  std::uint32_t last_ = 0;
  std::uint64_t out_of_order_ = 0;
};

}  // namespace tentacle::bench
