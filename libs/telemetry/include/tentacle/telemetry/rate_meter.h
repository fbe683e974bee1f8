// Sample rate over the interval between two reports.
#pragma once

#include <cstdint>

namespace tentacle::telemetry {

class RateMeter {
 public:
  void Count(std::uint64_t n = 1) noexcept { total_ += n; }
  std::uint64_t total() const { return total_; }

  /// Samples per second since the previous call (the first call measures from `start_ns`).
  double Sample(std::int64_t now_ns) noexcept;

  void Start(std::int64_t now_ns) noexcept {
    last_ns_ = now_ns;
    last_total_ = total_;
  }

 private:
  std::uint64_t total_ = 0;
  std::uint64_t last_total_ = 0;
  std::int64_t last_ns_ = 0;
};

}  // namespace tentacle::telemetry
