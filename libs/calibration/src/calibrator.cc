// Phase machine, robust levels and rejection reasons of the rest + reference calibration.
#include "tentacle/calibration/calibrator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "tentacle/calibration/profile_store.h"
#include "tentacle/calibration/robust_stats.h"
#include "tentacle/config/text_config.h"

namespace tentacle::calibration {
namespace {

// A phase must keep at least this much after its settle time, s: fewer samples make a median
// and a 95th percentile meaningless.
constexpr double kMinMeasuredDuration_s = 0.5;
// Upper bound on a phase buffer, samples (30 s at 1 kHz is 30 000): keeps a typo in the config
// from allocating gigabytes.
constexpr double kMaxBufferSamples = 10'000'000.0;

bool FiniteAtLeast(double value, double low) { return std::isfinite(value) && value >= low; }

std::size_t Samples(double duration_s, double rate_hz) {
  return static_cast<std::size_t>(std::llround(duration_s * rate_hz));
}

const char* MethodName(Method method) { return method == Method::kMvc ? "MVC" : "RVC"; }

}  // namespace

std::string CalibratorConfig::Validate() const {
  if (!(std::isfinite(sample_rate_hz) && sample_rate_hz > 0.0)) {
    return "sample_rate_hz must be > 0, got " + config::FormatValue(sample_rate_hz);
  }
  if (!(std::isfinite(max_phase_duration_s) && max_phase_duration_s > 0.0)) {
    return "max_phase_duration_s must be > 0, got " + config::FormatValue(max_phase_duration_s);
  }
  if (max_phase_duration_s * sample_rate_hz > kMaxBufferSamples) {
    return "max_phase_duration_s * sample_rate_hz must be at most " +
           config::FormatValue(kMaxBufferSamples) + " samples, got " +
           config::FormatValue(max_phase_duration_s * sample_rate_hz);
  }
  if (!FiniteAtLeast(rest_settle_s, 0.0)) {
    return "rest_settle_s must be >= 0, got " + config::FormatValue(rest_settle_s);
  }
  if (!FiniteAtLeast(contraction_settle_s, 0.0)) {
    return "contraction_settle_s must be >= 0, got " + config::FormatValue(contraction_settle_s);
  }
  if (!(mvc_quantile > 0.0 && mvc_quantile < 1.0)) {
    return "mvc_quantile must be in (0, 1), got " + config::FormatValue(mvc_quantile);
  }
  if (!(rvc_quantile > 0.0 && rvc_quantile < 1.0)) {
    return "rvc_quantile must be in (0, 1), got " + config::FormatValue(rvc_quantile);
  }
  if (!FiniteAtLeast(margin_spread_factor, 0.0)) {
    return "margin_spread_factor must be >= 0, got " + config::FormatValue(margin_spread_factor);
  }
  if (!FiniteAtLeast(margin_absolute_counts, 0.0)) {
    return "margin_absolute_counts must be >= 0, got " +
           config::FormatValue(margin_absolute_counts);
  }
  if (!(max_saturated_fraction >= 0.0 && max_saturated_fraction < 1.0)) {
    return "max_saturated_fraction must be in [0, 1), got " +
           config::FormatValue(max_saturated_fraction);
  }
  return {};
}

std::string CalibrationSession::Validate(const CalibratorConfig& config) const {
  std::string problem = CheckUserName(user);
  if (!problem.empty()) return "user: " + problem;
  if (method == Method::kRvc && !(reference_activation > 0.0 && reference_activation <= 1.0)) {
    return "reference_activation must be in (0, 1] for RVC, got " +
           config::FormatValue(reference_activation);
  }
  const auto check_phase = [&config](const char* name, double duration_s,
                                     double settle_s) -> std::string {
    const double shortest_s = settle_s + kMinMeasuredDuration_s;
    if (!(std::isfinite(duration_s) && duration_s >= shortest_s)) {
      return std::string(name) + " must be at least " + config::FormatValue(shortest_s) +
             " s (settle " + config::FormatValue(settle_s) + " s + " +
             config::FormatValue(kMinMeasuredDuration_s) + " s), got " +
             config::FormatValue(duration_s);
    }
    if (duration_s > config.max_phase_duration_s) {
      return std::string(name) + " must be at most max_phase_duration_s " +
             config::FormatValue(config.max_phase_duration_s) + " s, got " +
             config::FormatValue(duration_s);
    }
    return {};
  };
  problem = check_phase("rest_duration_s", rest_duration_s, config.rest_settle_s);
  if (!problem.empty()) return problem;
  return check_phase("contraction_duration_s", contraction_duration_s, config.contraction_settle_s);
}

Calibrator::Calibrator(const CalibratorConfig& config) : config_(config) {
  const std::string problem = config_.Validate();
  if (!problem.empty()) throw std::invalid_argument("calibrator config: " + problem);
  const auto capacity =
      static_cast<std::size_t>(std::ceil(config_.max_phase_duration_s * config_.sample_rate_hz));
  rest_.samples.assign(capacity, 0.0f);
  contraction_.samples.assign(capacity, 0.0f);
}

void Calibrator::Start(const CalibrationSession& session) {
  const std::string problem = session.Validate(config_);
  if (!problem.empty()) throw std::invalid_argument("calibration session: " + problem);
  session_ = session;
  if (session_.method == Method::kMvc) session_.reference_activation = 1.0;
  const auto arm = [rate_hz = config_.sample_rate_hz](PhaseBuffer& buffer, double duration_s,
                                                      double settle_s) {
    // Validate() bounds the duration by the buffer; the clamps only keep one sample kept.
    buffer.needed = std::clamp<std::size_t>(Samples(duration_s, rate_hz), 1, buffer.samples.size());
    buffer.settle = std::min(Samples(settle_s, rate_hz), buffer.needed - 1);
    buffer.seen = 0;
    buffer.saturated = 0;
  };
  arm(rest_, session_.rest_duration_s, config_.rest_settle_s);
  arm(contraction_, session_.contraction_duration_s, config_.contraction_settle_s);
  levels_ = CalibrationLevels{};
  reason_[0] = '\0';
  waiting_ = false;
  phase_ = Phase::kRest;
}

void Calibrator::Add(float envelope, bool saturated) noexcept {
  if (phase_ == Phase::kRest && !waiting_) {
    if (Accept(rest_, envelope, saturated, "rest") && rest_.seen == rest_.needed) FinishRest();
  } else if (phase_ == Phase::kContraction) {
    if (Accept(contraction_, envelope, saturated, "contraction") &&
        contraction_.seen == contraction_.needed) {
      FinishContraction();
    }
  }
}

bool Calibrator::Accept(PhaseBuffer& buffer, float envelope, bool saturated,
                        const char* phase_name) noexcept {
  if (!std::isfinite(envelope)) {
    // A NaN in the envelope means a broken chain upstream; no level computed from it is trusted.
    std::snprintf(reason_.data(), reason_.size(),
                  "%s phase: envelope sample at %.3f s is %s; check the EMG chain", phase_name,
                  static_cast<double>(buffer.seen) / config_.sample_rate_hz,
                  std::isnan(envelope) ? "NaN" : "infinite");
    Reject();
    return false;
  }
  if (buffer.seen >= buffer.settle) {
    buffer.samples[buffer.seen - buffer.settle] = envelope;
    if (saturated) ++buffer.saturated;
  }
  ++buffer.seen;
  return true;
}

void Calibrator::FinishRest() noexcept {
  const std::size_t kept = rest_.needed - rest_.settle;
  levels_.rest_saturated_fraction =
      static_cast<double>(rest_.saturated) / static_cast<double>(kept);
  if (levels_.rest_saturated_fraction > config_.max_saturated_fraction) {
    std::snprintf(reason_.data(), reason_.size(),
                  "rest phase: %.1f %% of raw samples at the ADC rail (limit %.1f %%); check the "
                  "electrodes and lower the amplifier gain",
                  100.0 * levels_.rest_saturated_fraction, 100.0 * config_.max_saturated_fraction);
    Reject();
    return;
  }
  float* first = rest_.samples.data();
  const float rest_level = QuantileInPlace(first, first + kept, 0.5);
  const float rest_spread = ScaledMadInPlace(first, first + kept, rest_level);
  levels_.rest_level = static_cast<double>(rest_level);
  levels_.rest_spread = static_cast<double>(rest_spread);
  levels_.required_margin =
      std::max(config_.margin_spread_factor * levels_.rest_spread, config_.margin_absolute_counts);
  if (config_.wait_for_next_phase) {
    waiting_ = true;
  } else {
    phase_ = Phase::kContraction;
  }
}

void Calibrator::FinishContraction() noexcept {
  const std::size_t kept = contraction_.needed - contraction_.settle;
  levels_.contraction_saturated_fraction =
      static_cast<double>(contraction_.saturated) / static_cast<double>(kept);
  const char* method = MethodName(session_.method);
  if (levels_.contraction_saturated_fraction > config_.max_saturated_fraction) {
    // A clipped contraction underestimates the reference, so activation would saturate early.
    std::snprintf(reason_.data(), reason_.size(),
                  "%s phase: %.1f %% of raw samples at the ADC rail (limit %.1f %%); lower the "
                  "amplifier gain",
                  method, 100.0 * levels_.contraction_saturated_fraction,
                  100.0 * config_.max_saturated_fraction);
    Reject();
    return;
  }
  float* first = contraction_.samples.data();
  levels_.reference_level =
      static_cast<double>(QuantileInPlace(first, first + kept, reference_quantile()));
  const double needed = levels_.rest_level + levels_.required_margin;
  if (!(levels_.reference_level >= needed && levels_.reference_level > levels_.rest_level)) {
    std::snprintf(
        reason_.data(), reason_.size(),
        "%s level %.1f does not clear rest %.1f by the required margin %.1f (the larger of "
        "%g x rest spread %.2f and %.1f counts)",
        method, levels_.reference_level, levels_.rest_level, levels_.required_margin,
        config_.margin_spread_factor, levels_.rest_spread, config_.margin_absolute_counts);
    Reject();
    return;
  }
  phase_ = Phase::kDone;
}

void Calibrator::Reject() noexcept {
  waiting_ = false;
  phase_ = Phase::kRejected;
}

bool Calibrator::NextPhase() noexcept {
  if (phase_ != Phase::kRest || !waiting_) return false;
  waiting_ = false;
  phase_ = Phase::kContraction;
  return true;
}

void Calibrator::Cancel() noexcept {
  phase_ = Phase::kIdle;
  waiting_ = false;
  reason_[0] = '\0';
}

bool Calibrator::waiting_for_next_phase() const noexcept {
  return phase_ == Phase::kRest && waiting_;
}

double Calibrator::phase_remaining_s() const noexcept {
  const PhaseBuffer* buffer = nullptr;
  if (phase_ == Phase::kRest && !waiting_) buffer = &rest_;
  if (phase_ == Phase::kContraction) buffer = &contraction_;
  if (buffer == nullptr) return 0.0;
  return static_cast<double>(buffer->needed - buffer->seen) / config_.sample_rate_hz;
}

double Calibrator::reference_quantile() const noexcept {
  return session_.method == Method::kMvc ? config_.mvc_quantile : config_.rvc_quantile;
}

tentacle::config::CalibrationProfile Calibrator::Profile() const {
  using tentacle::config::CalibrationProfile;
  if (phase_ != Phase::kDone) throw std::logic_error("calibration profile: calibration not done");
  CalibrationProfile profile;
  profile.set_user(session_.user);
  if (!session_.date.empty()) profile.set_date(session_.date);
  profile.set_channel(session_.channel);
  profile.set_method(session_.method == Method::kMvc ? CalibrationProfile::MVC
                                                     : CalibrationProfile::RVC);
  profile.set_rest_level(levels_.rest_level);
  profile.set_rest_spread(levels_.rest_spread);
  profile.set_reference_level(levels_.reference_level);
  profile.set_reference_activation(session_.reference_activation);
  profile.set_sample_rate_hz(config_.sample_rate_hz);
  profile.set_rest_duration_s(session_.rest_duration_s);
  profile.set_contraction_duration_s(session_.contraction_duration_s);
  profile.set_reference_quantile(reference_quantile());
  profile.set_saturated_fraction(levels_.contraction_saturated_fraction);
  return profile;
}

}  // namespace tentacle::calibration
