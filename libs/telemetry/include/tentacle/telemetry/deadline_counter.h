// Counts missed deadline periods from the gaps between samples.
//
// A gap of g between two samples on a topic with deadline period P misses floor(g / P) deadlines:
// 1 kHz paused for 100 ms under a 2 ms deadline misses 50. Counting from gaps gives the same
// figure on the writer side (whose own timers stop while the process is stopped) and the reader
// side, and a gap still open is counted up to "now" when a report is taken, so a silent topic
// shows its misses while it is silent. DDS's own deadline callbacks are counted separately.
#pragma once

#include <cstdint>

namespace tentacle::telemetry {

class DeadlineCounter {
 public:
  /// `period_ns` <= 0 disables counting (topic without deadline).
  explicit DeadlineCounter(std::int64_t period_ns = 0) : period_ns_(period_ns) {}

  void set_period_ns(std::int64_t period_ns) { period_ns_ = period_ns; }
  std::int64_t period_ns() const { return period_ns_; }

  /// A sample was written or received at `now_ns`. Returns the deadlines this gap missed.
  std::uint64_t OnSample(std::int64_t now_ns) noexcept;

  /// Missed deadlines including the open gap up to `now_ns` (monotonic in now_ns).
  std::uint64_t Total(std::int64_t now_ns) const noexcept;

  /// Stops counting the open gap (the writer went away): the gap is closed at `now_ns` and the
  /// next sample starts afresh.
  void Disarm(std::int64_t now_ns) noexcept;

  bool armed() const { return armed_; }

 private:
  std::uint64_t Missed(std::int64_t gap_ns) const noexcept;

  std::int64_t period_ns_;
  std::int64_t last_ns_ = 0;
  bool armed_ = false;
  std::uint64_t committed_ = 0;
};

}  // namespace tentacle::telemetry
