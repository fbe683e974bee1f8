#include "tentacle/dashboard/series.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tentacle::dashboard {

Series::Series(double bucket_s, std::size_t max_pending)
    : bucket_s_(bucket_s), max_pending_(max_pending < 2 ? 2 : max_pending) {
  if (!(bucket_s > 0.0) || !std::isfinite(bucket_s)) {
    throw std::invalid_argument("dashboard series: the bucket must be a positive time");
  }
}

void Series::Add(double t_s, double value) {
  if (!std::isfinite(t_s) || !std::isfinite(value)) {
    ++skipped_;
    return;
  }
  ++added_;
  // Buckets by index, one rounding for every comparison: a sample on a border belongs to one
  // bucket only.
  const double bucket = std::floor(t_s / bucket_s_);
  if (open_ && bucket != bucket_) Close();
  if (!open_) {
    open_ = true;
    bucket_ = bucket;
    lo_ = hi_ = {t_s, value};
    return;
  }
  if (value < lo_.v) lo_ = {t_s, value};
  if (value > hi_.v) hi_ = {t_s, value};
}

void Series::Close() {
  if (!open_) return;
  open_ = false;
  const bool one = lo_.t == hi_.t;
  const std::size_t n = one ? 1 : 2;
  while (pending_.size() + n > max_pending_) {
    // Nobody drains: keep the newest half.
    const std::size_t drop = std::min(pending_.size(), pending_.size() / 2 + n);
    overflowed_ += drop;
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(drop));
  }
  if (one) {
    pending_.push_back(lo_);
  } else if (lo_.t < hi_.t) {
    pending_.push_back(lo_);
    pending_.push_back(hi_);
  } else {
    pending_.push_back(hi_);
    pending_.push_back(lo_);
  }
}

void Series::Drain(double now_s, std::vector<double>& t, std::vector<double>& v) {
  if (open_ && std::floor(now_s / bucket_s_) > bucket_) Close();
  for (const Point& p : pending_) {
    t.push_back(p.t);
    v.push_back(p.v);
  }
  pending_.clear();
}

void Series::Clear() {
  open_ = false;
  pending_.clear();
}

}  // namespace tentacle::dashboard
