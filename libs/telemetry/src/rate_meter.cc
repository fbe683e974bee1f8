// Interval rate.
#include "tentacle/telemetry/rate_meter.h"

namespace tentacle::telemetry {

double RateMeter::Sample(std::int64_t now_ns) noexcept {
  const std::int64_t elapsed_ns = now_ns - last_ns_;
  const std::uint64_t counted = total_ - last_total_;
  last_ns_ = now_ns;
  last_total_ = total_;
  if (elapsed_ns <= 0) return 0.0;
  return static_cast<double>(counted) * 1e9 / static_cast<double>(elapsed_ns);
}

}  // namespace tentacle::telemetry
