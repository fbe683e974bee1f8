// Gap-based deadline accounting.
#include "tentacle/telemetry/deadline_counter.h"

namespace tentacle::telemetry {

std::uint64_t DeadlineCounter::Missed(std::int64_t gap_ns) const noexcept {
  if (period_ns_ <= 0 || gap_ns <= period_ns_) return 0;
  return static_cast<std::uint64_t>(gap_ns / period_ns_);
}

std::uint64_t DeadlineCounter::OnSample(std::int64_t now_ns) noexcept {
  std::uint64_t missed = armed_ ? Missed(now_ns - last_ns_) : 0;
  committed_ += missed;
  last_ns_ = now_ns;
  armed_ = true;
  return missed;
}

std::uint64_t DeadlineCounter::Total(std::int64_t now_ns) const noexcept {
  return committed_ + (armed_ ? Missed(now_ns - last_ns_) : 0);
}

void DeadlineCounter::Disarm(std::int64_t now_ns) noexcept {
  if (armed_) committed_ += Missed(now_ns - last_ns_);
  armed_ = false;
}

}  // namespace tentacle::telemetry
