// Min/max decimation of one signal for a live plot: the samples are grouped into buckets of a
// fixed length of time, and each bucket becomes its lowest and its highest sample, in their time
// order (one point when they are the same sample). A line through those points draws every spike
// a plot at that resolution can show, for a fixed number of points per second whatever the
// signal's rate: 1 kHz EMG in 10 ms buckets is 200 points/s instead of 1 000.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace tentacle::dashboard {

class Series {
 public:
  /// `bucket_s` > 0; at most `max_pending` points wait for Drain() (the oldest go first).
  explicit Series(double bucket_s, std::size_t max_pending = 20000);

  /// A sample at `t_s` (any time base, s). Non-finite values and times are skipped and counted.
  /// A time outside the open bucket closes it and opens another (also backwards: a clock step, a
  /// seek).
  void Add(double t_s, double value);
  /// Appends the points of every completed bucket to `t` and `v` and forgets them. The open
  /// bucket is completed too once `now_s` has passed its end, so a signal that stops (or comes
  /// slower than one sample per bucket) still shows its last samples.
  void Drain(double now_s, std::vector<double>& t, std::vector<double>& v);
  /// Forgets everything (a recording was seeked).
  void Clear();

  double bucket_s() const { return bucket_s_; }
  std::uint64_t added() const { return added_; }
  std::uint64_t skipped() const { return skipped_; }
  /// Points lost because nobody drained them in time.
  std::uint64_t overflowed() const { return overflowed_; }

 private:
  struct Point {
    double t = 0.0, v = 0.0;
  };
  void Close();

  double bucket_s_;
  std::size_t max_pending_;
  bool open_ = false;
  double bucket_ = 0.0;  // floor(t / bucket_s) of the open bucket
  Point lo_, hi_;
  std::vector<Point> pending_;
  std::uint64_t added_ = 0, skipped_ = 0, overflowed_ = 0;
};

}  // namespace tentacle::dashboard
