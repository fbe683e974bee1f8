// The contact detector's state machine: idle -> settling -> baseline -> armed -> detected, reset
// whenever the motion stops or reverses; one step per point of the time grid the samples are
// interpolated onto (contact_detector.h says why).
#include "tentacle/detection/contact_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace tentacle::detection {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Grid points this close to a value's time, in periods, are taken to lie on it.
constexpr double kSnapPeriods = 1e-6;

std::string Describe(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// Samples in `duration_s` at `rate_hz`, rounded; the caller has checked both are finite.
double SamplesIn(double duration_s, double rate_hz) { return std::round(duration_s * rate_hz); }

}  // namespace

std::string ValidateConfig(const ContactDetectorConfig& c) {
  auto bad = [](const char* field, double value, const std::string& why) {
    return std::string(field) + ": " + Describe(value) + " " + why;
  };
  if (!std::isfinite(c.sample_rate_hz) || c.sample_rate_hz <= 0.0) {
    return bad("sample_rate_hz", c.sample_rate_hz, "must be a finite rate above 0 Hz");
  }
  const double nyquist_hz = c.sample_rate_hz / 2.0;
  if (c.median_samples < 1 || c.median_samples > kMaxMedianSamples || c.median_samples % 2 == 0) {
    return bad("median_samples", c.median_samples,
               "must be odd and in 1.." + std::to_string(kMaxMedianSamples));
  }
  if (!std::isfinite(c.cutoff_hz) || c.cutoff_hz <= 0.0) {
    return bad("cutoff_hz", c.cutoff_hz, "must be a finite frequency above 0 Hz");
  }
  if (c.cutoff_hz >= nyquist_hz) {
    return bad("cutoff_hz", c.cutoff_hz,
               "is not below the Nyquist frequency " + Describe(nyquist_hz) + " Hz");
  }
  if (!std::isfinite(c.settle_s) || c.settle_s < 0.0) {
    return bad("settle_s", c.settle_s, "must be a finite time >= 0 s");
  }
  if (SamplesIn(c.settle_s, c.sample_rate_hz) > kMaxWindowSamples) {
    return bad("settle_s", c.settle_s,
               "is more than " + std::to_string(kMaxWindowSamples) + " samples");
  }
  if (!std::isfinite(c.baseline_s) || c.baseline_s <= 0.0) {
    return bad("baseline_s", c.baseline_s, "must be a finite time above 0 s");
  }
  const double baseline_samples = SamplesIn(c.baseline_s, c.sample_rate_hz);
  if (baseline_samples < kMinBaselineSamples) {
    return bad("baseline_s", c.baseline_s,
               "s is " + Describe(baseline_samples) + " samples at " + Describe(c.sample_rate_hz) +
                   " Hz; at least " + std::to_string(kMinBaselineSamples) + " are needed");
  }
  if (baseline_samples > kMaxWindowSamples) {
    return bad("baseline_s", c.baseline_s,
               "is more than " + std::to_string(kMaxWindowSamples) + " samples");
  }
  if (!std::isfinite(c.k) || c.k <= 0.0) {
    return bad("k", c.k, "must be a finite number above 0");
  }
  if (c.consecutive < 0 || c.consecutive > kMaxWindowSamples) {
    return bad("consecutive", c.consecutive, "must be in 0.." + std::to_string(kMaxWindowSamples));
  }
  if (!std::isfinite(c.motion_threshold_rad_s) || c.motion_threshold_rad_s < 0.0) {
    return bad("motion_threshold_rad_s", c.motion_threshold_rad_s,
               "must be a finite velocity >= 0 rad/s");
  }
  if (!std::isfinite(c.min_sigma_ma_s) || c.min_sigma_ma_s < 0.0) {
    return bad("min_sigma_ma_s", c.min_sigma_ma_s, "must be a finite slope >= 0 mA/s");
  }
  // Two periods at least, or every ordinary interval with a little jitter would be a gap.
  const double min_gap_s = 2.0 / c.sample_rate_hz;
  if (!std::isfinite(c.max_gap_s) || c.max_gap_s < min_gap_s) {
    return bad("max_gap_s", c.max_gap_s,
               "must be a finite time of at least two grid periods (" + Describe(min_gap_s) +
                   " s at " + Describe(c.sample_rate_hz) + " Hz)");
  }
  if (SamplesIn(c.max_gap_s, c.sample_rate_hz) > kMaxWindowSamples) {
    return bad("max_gap_s", c.max_gap_s,
               "is more than " + std::to_string(kMaxWindowSamples) + " grid points");
  }
  return {};
}

ContactDetectorConfig PaperRule() {
  ContactDetectorConfig c;
  c.cutoff_hz = 15.0;
  c.settle_s = 0.2;
  c.baseline_s = 0.5;
  c.motion_compensation = false;
  return c;
}

const char* PhaseName(Phase phase) {
  switch (phase) {
    case Phase::kIdle:
      return "idle";
    case Phase::kSettling:
      return "settling";
    case Phase::kBaseline:
      return "baseline";
    case Phase::kArmed:
      return "armed";
    case Phase::kDetected:
      return "detected";
  }
  return "unknown";
}

namespace {

// Validates before any member is built, so a bad cutoff never reaches the filter design.
const ContactDetectorConfig& Checked(const ContactDetectorConfig& config) {
  std::string error = ValidateConfig(config);
  if (!error.empty()) throw std::invalid_argument(error);
  return config;
}

}  // namespace

ContactDetector::ContactDetector(const ContactDetectorConfig& config)
    : config_(Checked(config)),
      filter_(config.cutoff_hz, config.sample_rate_hz),
      velocity_filter_(config.cutoff_hz, config.sample_rate_hz),
      settle_samples_(static_cast<int>(SamplesIn(config.settle_s, config.sample_rate_hz))),
      period_s_(1.0 / config.sample_rate_hz),
      // A gap within max_gap_s, the medians a bridge waits for, the own point and rounding.
      max_steps_(static_cast<std::int64_t>(SamplesIn(config.max_gap_s, config.sample_rate_hz)) +
                 static_cast<std::int64_t>(kBridgeSamples) + 2),
      baseline_(static_cast<std::size_t>(SamplesIn(config.baseline_s, config.sample_rate_hz))),
      baseline_dv_(config.motion_compensation ? baseline_.size() : 0),
      baseline_da_(config.motion_compensation ? baseline_.size() : 0),
      scratch_(baseline_.size()) {
  Reset();
}

void ContactDetector::Reset() noexcept {
  phase_ = Phase::kIdle;
  primed_ = false;
  median_ring_.fill(0.0);
  median_next_ = 0;
  last_current_ma_ = 0.0;
  last_velocity_rad_s_ = 0.0;
  grid_origin_s_ = 0.0;
  grid_next_ = 0;
  anchor_ = Point{};
  last_point_t_s_ = 0.0;
  last_t_s_ = 0.0;
  last_valid_t_s_ = 0.0;
  have_time_ = false;
  history_count_ = 0;
  history_next_ = 0;
  bridging_ = false;
  bridge_judged_ = true;
  bridge_count_ = 0;
  filtered_ma_ = kNaN;
  slope_ma_s_ = 0.0;
  compared_ma_s_ = 0.0;
  filtered_velocity_ = 0.0;
  dv_ = 0.0;
  da_ = 0.0;
  velocity_gain_ = 0.0;
  acceleration_gain_ = 0.0;
  direction_ = 0;
  settle_left_ = 0;
  baseline_count_ = 0;
  mean_ma_s_ = kNaN;
  std_ma_s_ = kNaN;
  threshold_ma_s_ = kNaN;
  run_ = 0;
  motion_start_s_ = 0.0;
  invalid_samples_ = 0;
  motions_ = 0;
  gaps_ = 0;
  grid_steps_ = 0;
}

ContactDetector::Point ContactDetector::Despike(double t_s, double current_ma,
                                                double velocity_rad_s) noexcept {
  const auto n = static_cast<std::size_t>(config_.median_samples);
  median_ring_[median_next_] = current_ma;
  median_time_ring_[median_next_] = t_s;
  median_velocity_ring_[median_next_] = velocity_rad_s;
  median_next_ = median_next_ + 1 == n ? 0 : median_next_ + 1;
  // The median of n readings estimates the current at the middle one's time, (n - 1) / 2
  // samples back. Placed at the newest time instead, the median just after a gap would still be
  // a value from before it, and the rise across the gap would arrive as a step one sample later.
  const std::size_t newest = median_next_ == 0 ? n - 1 : median_next_ - 1;
  const std::size_t back = (n - 1) / 2;
  const std::size_t middle = newest >= back ? newest - back : newest + n - back;
  Point point{median_time_ring_[middle], current_ma, median_velocity_ring_[middle]};
  if (n == 1) return point;
  if (n == 3) {
    const double a = median_ring_[0];
    const double b = median_ring_[1];
    point.current_ma = std::max(std::min(a, b), std::min(std::max(a, b), median_ring_[2]));
    return point;
  }
  // Longer windows: pad to kMaxMedianSamples with equally many -inf and +inf, which leaves the
  // median unchanged, and sort with a fixed odd-even transposition network of min/max, so the
  // compiler unrolls it and no branch depends on the (noisy) data.
  std::array<double, kMaxMedianSamples> v{};
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const std::size_t pad = (kMaxMedianSamples - n) / 2;
  for (std::size_t i = 0; i < pad; ++i) {
    v[i] = -kInf;
    v[kMaxMedianSamples - 1 - i] = kInf;
  }
  for (std::size_t i = 0; i < n; ++i) v[pad + i] = median_ring_[i];
  for (std::size_t round = 0; round < kMaxMedianSamples; ++round) {
    for (std::size_t i = round % 2; i + 1 < kMaxMedianSamples; i += 2) {
      const double lo = std::min(v[i], v[i + 1]);
      v[i + 1] = std::max(v[i], v[i + 1]);
      v[i] = lo;
    }
  }
  point.current_ma = v[kMaxMedianSamples / 2];
  return point;
}

void ContactDetector::StartMotion(int direction, double t_s) noexcept {
  // The velocity's slope is kept directed like the current's; a new sign turns it over, so its
  // derivative does not see a jump that is only the change of sign.
  const double old_sign = config_.directional && direction_ < 0 ? -1.0 : 1.0;
  const double new_sign = config_.directional && direction < 0 ? -1.0 : 1.0;
  if (old_sign != new_sign) dv_ = -dv_;
  EndMotion();
  direction_ = direction;
  motion_start_s_ = t_s;
  settle_left_ = settle_samples_;
  phase_ = settle_left_ > 0 ? Phase::kSettling : Phase::kBaseline;
  ++motions_;
}

void ContactDetector::EndMotion() noexcept {
  phase_ = Phase::kIdle;
  direction_ = 0;
  baseline_count_ = 0;
  mean_ma_s_ = kNaN;
  std_ma_s_ = kNaN;
  threshold_ma_s_ = kNaN;
  velocity_gain_ = 0.0;
  acceleration_gain_ = 0.0;
  run_ = 0;
}

void ContactDetector::StepVelocity(double velocity_rad_s, double sign) noexcept {
  const double filtered = velocity_filter_.Step(velocity_rad_s);
  const double dv = (filtered - filtered_velocity_) * config_.sample_rate_hz * sign;
  da_ = (dv - dv_) * config_.sample_rate_hz;
  dv_ = dv;
  filtered_velocity_ = filtered;
}

namespace {

struct MotionFit {
  double beta = 0.0;   // per unit of the velocity's slope
  double gamma = 0.0;  // per unit of its derivative
};

// Least squares of y on v and a over [first, last), centred (the constant is the residual's
// mean, which mu takes).
MotionFit FitRange(const std::vector<double>& y, const std::vector<double>& v,
                   const std::vector<double>& a, std::size_t first, std::size_t last) {
  double mean_y = 0.0, mean_v = 0.0, mean_a = 0.0;
  for (std::size_t i = first; i < last; ++i) {
    mean_y += y[i];
    mean_v += v[i];
    mean_a += a[i];
  }
  const auto count = static_cast<double>(last - first);
  mean_y /= count;
  mean_v /= count;
  mean_a /= count;
  double svv = 0.0, saa = 0.0, sva = 0.0, svy = 0.0, say = 0.0;
  for (std::size_t i = first; i < last; ++i) {
    const double dy = y[i] - mean_y;
    const double dv = v[i] - mean_v;
    const double da = a[i] - mean_a;
    svv += dv * dv;
    saa += da * da;
    sva += dv * da;
    svy += dv * dy;
    say += da * dy;
  }
  MotionFit fit;
  const double det = svv * saa - sva * sva;
  if (det > 1e-9 * svv * saa && det > 0.0) {
    fit.beta = (saa * svy - sva * say) / det;
    fit.gamma = (svv * say - sva * svy) / det;
  } else if (svv > 0.0) {
    fit.beta = svy / svv;
  }
  return fit;
}

// Share of the variance of y over [first, last) that is left after taking out `fit`.
double ResidualShare(const std::vector<double>& y, const std::vector<double>& v,
                     const std::vector<double>& a, std::size_t first, std::size_t last,
                     const MotionFit& fit) {
  const auto count = static_cast<double>(last - first);
  double mean_y = 0.0, mean_r = 0.0;
  for (std::size_t i = first; i < last; ++i) {
    mean_y += y[i];
    mean_r += y[i] - fit.beta * v[i] - fit.gamma * a[i];
  }
  mean_y /= count;
  mean_r /= count;
  double syy = 0.0, srr = 0.0;
  for (std::size_t i = first; i < last; ++i) {
    const double r = y[i] - fit.beta * v[i] - fit.gamma * a[i] - mean_r;
    syy += (y[i] - mean_y) * (y[i] - mean_y);
    srr += r * r;
  }
  return syy > 0.0 ? srr / syy : 1.0;
}

}  // namespace

void ContactDetector::FitMotion(std::size_t n) noexcept {
  // The fit is kept only when it holds out of sample: fitted on each half of the window, it
  // must take at least kMinExplainedVariance of the slope's variance out of the other half.
  // The window holds few independent values (the slope is low-passed), and a fit to noise would
  // look good in sample, shrink sigma and arm a threshold the next noise crosses; at a steady
  // speed the regressors hold only the filter's fading start transient.
  const std::size_t half = n / 2;
  const MotionFit early = FitRange(baseline_, baseline_dv_, baseline_da_, 0, half);
  const MotionFit late = FitRange(baseline_, baseline_dv_, baseline_da_, half, n);
  const double keep = 1.0 - kMinExplainedVariance;
  const bool holds = ResidualShare(baseline_, baseline_dv_, baseline_da_, half, n, early) <= keep &&
                     ResidualShare(baseline_, baseline_dv_, baseline_da_, 0, half, late) <= keep;
  const MotionFit fit = holds ? FitRange(baseline_, baseline_dv_, baseline_da_, 0, n) : MotionFit{};
  velocity_gain_ = fit.beta;
  acceleration_gain_ = fit.gamma;
  for (std::size_t i = 0; i < n; ++i) {
    baseline_[i] -= velocity_gain_ * baseline_dv_[i] + acceleration_gain_ * baseline_da_[i];
  }
}

double ContactDetector::Median(std::size_t n) noexcept {
  const auto first = scratch_.begin();
  const auto middle = first + static_cast<std::ptrdiff_t>(n / 2);
  std::nth_element(first, middle, first + static_cast<std::ptrdiff_t>(n));
  if (n % 2 == 1) return *middle;
  // Even count: the mean of the two central order statistics; the lower one is the largest of
  // the lower half, which nth_element has left unordered in front of `middle`.
  return 0.5 * (*middle + *std::max_element(first, middle));
}

void ContactDetector::FinishBaseline() noexcept {
  const std::size_t n = baseline_count_;
  if (config_.motion_compensation) FitMotion(n);
  double center = 0.0;  // mean, or median when robust
  double sigma = 0.0;
  if (config_.robust) {
    std::copy(baseline_.begin(), baseline_.begin() + static_cast<std::ptrdiff_t>(n),
              scratch_.begin());
    center = Median(n);
    for (std::size_t i = 0; i < n; ++i) scratch_[i] = std::fabs(baseline_[i] - center);
    sigma = kMadToSigma * Median(n);
  } else {
    // Two passes over the stored window: exact, and Update() pays only for one store.
    for (std::size_t i = 0; i < n; ++i) center += baseline_[i];
    center /= static_cast<double>(n);
    double sum_sq = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      sum_sq += (baseline_[i] - center) * (baseline_[i] - center);
    }
    // Degrees of freedom: one for the mean, two more when the motion fit was kept.
    const bool fitted = velocity_gain_ != 0.0 || acceleration_gain_ != 0.0;
    sigma = std::sqrt(sum_sq / static_cast<double>(n - (fitted ? 3 : 1)));
  }
  mean_ma_s_ = center;
  std_ma_s_ = std::max(sigma, config_.min_sigma_ma_s);
  threshold_ma_s_ = mean_ma_s_ + config_.k * std_ma_s_;
  run_ = 0;
  phase_ = Phase::kArmed;
}

std::optional<Detection> ContactDetector::Update(double t_s, double current_ma,
                                                 double velocity_rad_s) noexcept {
  return Update(t_s, current_ma, velocity_rad_s, velocity_rad_s);
}

std::optional<Detection> ContactDetector::Update(double t_s, double current_ma,
                                                 double velocity_rad_s,
                                                 double present_velocity_rad_s) noexcept {
  if (!std::isfinite(t_s)) {  // no place on the grid: counted, nothing advances
    ++invalid_samples_;
    run_ = 0;
    return std::nullopt;
  }
  // Across a long gap (or a clock step back) the filter state and the motion's baseline describe
  // data too old to extend; start over as on a new motion. This also bounds AdvanceTo().
  if (primed_ &&
      (t_s - last_valid_t_s_ > config_.max_gap_s || t_s < last_t_s_ - config_.max_gap_s)) {
    ++gaps_;
    EndMotion();
    primed_ = false;
    have_time_ = false;
  }
  const bool later = !have_time_ || t_s > last_t_s_;
  const bool valid = std::isfinite(current_ma) && std::isfinite(velocity_rad_s) &&
                     (!config_.motion_compensation || std::isfinite(present_velocity_rad_s));
  if (!valid) {
    ++invalid_samples_;
    run_ = 0;
  }
  if (!primed_) {
    if (!valid) {
      if (later) {
        last_t_s_ = t_s;
        have_time_ = true;
      }
      return std::nullopt;
    }
    UpdateMotion(t_s, velocity_rad_s);
    Prime(t_s, current_ma, present_velocity_rad_s);
    return Judge(t_s) ? std::optional<Detection>(detection_) : std::nullopt;
  }
  if (!later) {  // only the motion bookkeeping sees it
    if (valid) UpdateMotion(t_s, velocity_rad_s);
    return std::nullopt;
  }
  last_t_s_ = t_s;
  // A lost reading enters the running median as the last valid one, as a reading would; time
  // runs on (the settling clock), its points are not judged, and the motion state is kept.
  const Point point = valid ? Despike(t_s, current_ma, present_velocity_rad_s)
                            : Despike(t_s, last_current_ma_, last_velocity_rad_s_);
  if (valid) {
    last_current_ma_ = current_ma;
    last_velocity_rad_s_ = present_velocity_rad_s;
    last_valid_t_s_ = t_s;
  }
  return Feed(point, t_s, valid, velocity_rad_s) ? std::optional<Detection>(detection_)
                                                 : std::nullopt;
}

// A gap is bridged in a straight line from the mean of the kBridgeSamples medians before it to
// the mean of the kBridgeSamples after it, each at its mean time; the medians after it wait for
// that. Unbiased for a current that changes linearly across the gap (the true average slope),
// with the noise of a mean at each end rather than of one reading.
bool ContactDetector::Feed(Point point, double t_s, bool valid, double velocity_rad_s) noexcept {
  // Between single medians (a bridge's end is a mean, half a window back).
  const bool gap = point.t_s - last_point_t_s_ > kGapPeriods * period_s_;
  last_point_t_s_ = point.t_s;
  if (!bridging_ && gap) {
    bridging_ = true;
    bridge_judged_ = true;
    bridge_start_ = HistoryMean();
    bridge_sum_ = Point{};
    bridge_count_ = 0;
  }
  PushHistory(point);
  bool judged = valid;
  if (bridging_) {
    bridge_sum_.t_s += point.t_s;
    bridge_sum_.current_ma += point.current_ma;
    bridge_sum_.velocity_rad_s += point.velocity_rad_s;
    bridge_judged_ = bridge_judged_ && valid;
    if (++bridge_count_ < kBridgeSamples) {
      if (valid) UpdateMotion(t_s, velocity_rad_s);
      return false;
    }
    const auto count = static_cast<double>(bridge_count_);
    point = Point{bridge_sum_.t_s / count, bridge_sum_.current_ma / count,
                  bridge_sum_.velocity_rad_s / count};
    judged = bridge_judged_;
    anchor_ = bridge_start_;
    bridging_ = false;
  }
  const double half_period_s = 0.5 * period_s_;
  // The points before this median's own belong to the motion as it was known until now.
  // At most one detection per motion, and a new motion cannot arm within one sample's points.
  // (Usually none: checked here, as AdvanceTo() is not worth a call for nothing.)
  const double next_s = grid_origin_s_ + static_cast<double>(grid_next_) * period_s_;
  const bool detected = next_s <= point.t_s - half_period_s &&
                        AdvanceTo(point.t_s - half_period_s, t_s, point, judged);
  if (valid) UpdateMotion(t_s, velocity_rad_s);
  const bool own = AdvanceTo(point.t_s + half_period_s, t_s, point, judged);
  anchor_ = point;
  return detected || own;
}

void ContactDetector::PushHistory(const Point& point) noexcept {
  history_[history_next_] = point;
  history_next_ = history_next_ + 1 == kBridgeSamples ? 0 : history_next_ + 1;
  history_count_ = std::min(history_count_ + 1, kBridgeSamples);
}

ContactDetector::Point ContactDetector::HistoryMean() const noexcept {
  Point mean;
  for (std::size_t i = 0; i < history_count_; ++i) {
    mean.t_s += history_[i].t_s;
    mean.current_ma += history_[i].current_ma;
    mean.velocity_rad_s += history_[i].velocity_rad_s;
  }
  const auto count = static_cast<double>(history_count_);  // >= 1 once primed
  mean.t_s /= count;
  mean.current_ma /= count;
  mean.velocity_rad_s /= count;
  return mean;
}

void ContactDetector::UpdateMotion(double t_s, double velocity_rad_s) noexcept {
  const double moving = config_.motion_threshold_rad_s;
  const int direction = velocity_rad_s > moving ? 1 : (velocity_rad_s < -moving ? -1 : 0);
  if (direction == 0) {
    if (phase_ != Phase::kIdle) EndMotion();
  } else if (phase_ == Phase::kIdle || direction != direction_) {
    StartMotion(direction, t_s);
  }
}

void ContactDetector::Prime(double t_s, double current_ma, double present_velocity_rad_s) noexcept {
  // The filter runs through idle time and across motions: the current is one continuous signal,
  // and restarting the filter at each motion start would itself create a slope transient. Only
  // the first sample and a gap over max_gap_s prime it. The median's window is filled as if the
  // reading had been there a whole window, one grid period apart, so the next median stands for
  // this sample's time.
  const auto n = static_cast<std::size_t>(config_.median_samples);
  median_ring_.fill(current_ma);
  median_velocity_ring_.fill(present_velocity_rad_s);
  for (std::size_t i = 0; i < n; ++i) {
    median_time_ring_[i] = t_s - static_cast<double>(n - 1 - i) * period_s_;
  }
  median_next_ = 0;
  const double middle_s = t_s - static_cast<double>((n - 1) / 2) * period_s_;
  filter_.Prime(current_ma);
  filtered_ma_ = current_ma;
  velocity_filter_.Prime(present_velocity_rad_s);
  filtered_velocity_ = present_velocity_rad_s;
  dv_ = 0.0;
  da_ = 0.0;
  primed_ = true;
  slope_ma_s_ = 0.0;
  compared_ma_s_ = 0.0;
  // The median this reading stands for is grid point 0.
  grid_origin_s_ = middle_s;
  grid_next_ = 1;
  ++grid_steps_;
  anchor_ = Point{middle_s, current_ma, present_velocity_rad_s};
  last_point_t_s_ = middle_s;
  history_count_ = 0;
  history_next_ = 0;
  PushHistory(anchor_);
  bridging_ = false;
  last_current_ma_ = current_ma;
  last_velocity_rad_s_ = present_velocity_rad_s;
  last_t_s_ = t_s;
  last_valid_t_s_ = t_s;
  have_time_ = true;
}

bool ContactDetector::AdvanceTo(double limit_s, double t_s, const Point& to, bool judged) noexcept {
  bool detected = false;
  const double span_s = to.t_s - anchor_.t_s;  // > 0 whenever a point lies before to.t_s
  // A point within rounding of the median's time takes it as it is, so uniform input feeds the
  // filter exactly the readings (the per-sample detector, bit for bit).
  const double snap_s = kSnapPeriods * period_s_;
  // Bounded by max_steps_ as well as by time, so no input can make one call run away.
  for (std::int64_t i = 0; i < max_steps_; ++i) {
    // From the origin, not accumulated, so rounding does not add up over a long run.
    const double g_s = grid_origin_s_ + static_cast<double>(grid_next_) * period_s_;
    if (!(g_s <= limit_s)) break;
    ++grid_next_;
    double x = to.current_ma;
    double v = to.velocity_rad_s;
    if (to.t_s - g_s > snap_s) {
      const double w = (g_s - anchor_.t_s) / span_s;
      x = anchor_.current_ma + (to.current_ma - anchor_.current_ma) * w;
      v = anchor_.velocity_rad_s + (to.velocity_rad_s - anchor_.velocity_rad_s) * w;
    }
    detected = Step(t_s, x, v, judged) || detected;
  }
  return detected;
}

bool ContactDetector::Step(double t_s, double value_ma, double velocity_rad_s,
                           bool judged) noexcept {
  ++grid_steps_;
  const double sign = config_.directional && direction_ < 0 ? -1.0 : 1.0;
  const double filtered = filter_.Step(value_ma);
  slope_ma_s_ = (filtered - filtered_ma_) * config_.sample_rate_hz * sign;
  filtered_ma_ = filtered;
  if (config_.motion_compensation) StepVelocity(velocity_rad_s, sign);
  if (!judged) {
    run_ = 0;
    // Time passes during settling even when the reading is lost.
    if (phase_ == Phase::kSettling && --settle_left_ <= 0) phase_ = Phase::kBaseline;
    return false;
  }
  compared_ma_s_ = slope_ma_s_;
  return Judge(t_s);
}

bool ContactDetector::Judge(double t_s) noexcept {
  switch (phase_) {
    case Phase::kIdle:
    case Phase::kDetected:
      return false;
    case Phase::kSettling:
      if (--settle_left_ <= 0) phase_ = Phase::kBaseline;
      return false;
    case Phase::kBaseline:
      if (config_.motion_compensation) {
        baseline_dv_[baseline_count_] = dv_;
        baseline_da_[baseline_count_] = da_;
      }
      baseline_[baseline_count_++] = slope_ma_s_;
      if (baseline_count_ == baseline_.size()) FinishBaseline();
      return false;
    case Phase::kArmed:
      break;
  }

  if (config_.motion_compensation) {
    compared_ma_s_ = slope_ma_s_ - velocity_gain_ * dv_ - acceleration_gain_ * da_;
  }
  if (!(compared_ma_s_ > threshold_ma_s_)) {
    run_ = 0;
    return false;
  }
  if (++run_ <= config_.consecutive) return false;
  phase_ = Phase::kDetected;
  detection_.t_s = t_s;
  detection_.slope_ma_s = compared_ma_s_;
  detection_.velocity_gain = velocity_gain_;
  detection_.acceleration_gain = acceleration_gain_;
  detection_.threshold_ma_s = threshold_ma_s_;
  detection_.mean_ma_s = mean_ma_s_;
  detection_.std_ma_s = std_ma_s_;
  detection_.filtered_ma = filtered_ma_;
  detection_.motion_start_s = motion_start_s_;
  return true;
}

}  // namespace tentacle::detection
