// The contact detector's state machine: idle -> settling -> baseline -> armed -> detected, reset
// whenever the motion stops or reverses.
#include "tentacle/detection/contact_detector.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace tentacle::detection {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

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
  return {};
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
  filtered_ma_ = kNaN;
  slope_ma_s_ = 0.0;
  compared_ma_s_ = 0.0;
  filtered_velocity_ = 0.0;
  dv_ = 0.0;
  da_ = 0.0;
  velocity_gain_ = 0.0;
  acceleration_gain_ = 0.0;
  last_velocity_rad_s_ = 0.0;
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
}

double ContactDetector::Despike(double current_ma) noexcept {
  const auto n = static_cast<std::size_t>(config_.median_samples);
  if (n == 1) return current_ma;
  median_ring_[median_next_] = current_ma;
  median_next_ = median_next_ + 1 == n ? 0 : median_next_ + 1;
  if (n == 3) {
    const double a = median_ring_[0];
    const double b = median_ring_[1];
    return std::max(std::min(a, b), std::min(std::max(a, b), median_ring_[2]));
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
  return v[kMaxMedianSamples / 2];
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
  const bool holds =
      ResidualShare(baseline_, baseline_dv_, baseline_da_, half, n, early) <= keep &&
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
  const bool valid = std::isfinite(current_ma) && std::isfinite(velocity_rad_s) &&
                     (!config_.motion_compensation || std::isfinite(present_velocity_rad_s));
  if (!valid) {
    ++invalid_samples_;
    run_ = 0;
    if (primed_) {
      const double sign = config_.directional && direction_ < 0 ? -1.0 : 1.0;
      const double filtered = filter_.Step(Despike(last_current_ma_));
      slope_ma_s_ = (filtered - filtered_ma_) * config_.sample_rate_hz * sign;
      filtered_ma_ = filtered;
      if (config_.motion_compensation) StepVelocity(last_velocity_rad_s_, sign);
    }
    // Time passes during settling even when the reading is lost.
    if (phase_ == Phase::kSettling && --settle_left_ <= 0) phase_ = Phase::kBaseline;
    return std::nullopt;
  }

  // Motion bookkeeping first, so the sample is judged within the motion it belongs to.
  const double moving = config_.motion_threshold_rad_s;
  const int direction = velocity_rad_s > moving ? 1 : (velocity_rad_s < -moving ? -1 : 0);
  if (direction == 0) {
    if (phase_ != Phase::kIdle) EndMotion();
  } else if (phase_ == Phase::kIdle || direction != direction_) {
    StartMotion(direction, t_s);
  }

  // The filter runs through idle time and across motions: the current is one continuous signal,
  // and restarting the filter at each motion start would itself create a slope transient.
  if (!primed_) {
    median_ring_.fill(current_ma);
    median_next_ = 0;
    filter_.Prime(current_ma);
    filtered_ma_ = current_ma;
    velocity_filter_.Prime(present_velocity_rad_s);
    filtered_velocity_ = present_velocity_rad_s;
    dv_ = 0.0;
    da_ = 0.0;
    primed_ = true;
    slope_ma_s_ = 0.0;
  } else {
    const double filtered = filter_.Step(Despike(current_ma));
    const double sign = config_.directional && direction_ < 0 ? -1.0 : 1.0;
    slope_ma_s_ = (filtered - filtered_ma_) * config_.sample_rate_hz * sign;
    filtered_ma_ = filtered;
    if (config_.motion_compensation) StepVelocity(present_velocity_rad_s, sign);
  }
  last_current_ma_ = current_ma;
  last_velocity_rad_s_ = present_velocity_rad_s;
  compared_ma_s_ = slope_ma_s_;

  switch (phase_) {
    case Phase::kIdle:
    case Phase::kDetected:
      return std::nullopt;
    case Phase::kSettling:
      if (--settle_left_ <= 0) phase_ = Phase::kBaseline;
      return std::nullopt;
    case Phase::kBaseline:
      if (config_.motion_compensation) {
        baseline_dv_[baseline_count_] = dv_;
        baseline_da_[baseline_count_] = da_;
      }
      baseline_[baseline_count_++] = slope_ma_s_;
      if (baseline_count_ == baseline_.size()) FinishBaseline();
      return std::nullopt;
    case Phase::kArmed:
      break;
  }

  if (config_.motion_compensation) {
    compared_ma_s_ = slope_ma_s_ - velocity_gain_ * dv_ - acceleration_gain_ * da_;
  }
  if (!(compared_ma_s_ > threshold_ma_s_)) {
    run_ = 0;
    return std::nullopt;
  }
  if (++run_ <= config_.consecutive) return std::nullopt;
  phase_ = Phase::kDetected;
  Detection detection;
  detection.t_s = t_s;
  detection.slope_ma_s = compared_ma_s_;
  detection.velocity_gain = velocity_gain_;
  detection.acceleration_gain = acceleration_gain_;
  detection.threshold_ma_s = threshold_ma_s_;
  detection.mean_ma_s = mean_ma_s_;
  detection.std_ma_s = std_ma_s_;
  detection.filtered_ma = filtered_ma_;
  detection.motion_start_s = motion_start_s_;
  return detection;
}

}  // namespace tentacle::detection
