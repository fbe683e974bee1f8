// Sensorless contact detection on one servo's motor current (the paper's "Sensorless Object
// Detection"): the current is cleared of isolated spikes by a short running median, low-pass
// filtered and differentiated sample by sample, and contact is declared when the slope stays
// above an adaptive threshold mu + k sigma for more than `consecutive` samples. mu and sigma are statistics of the *slope* over a baseline window taken
// near the start of every motion, after a settling time, so each motion gets its own threshold.
// Causal, one sample in, at most one detection out; every buffer is allocated at construction and
// Update() never touches the heap. No middleware: a service feeds it plain values.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "tentacle/detection/low_pass.h"

namespace tentacle::detection {

/// Configuration; the defaults are argued in docs/detection.md.
struct ContactDetectorConfig {
  /// Rate at which Update() is called, Hz. The filter and every duration below are converted to
  /// samples with it.
  double sample_rate_hz = 500.0;
  /// Window of the running median applied to the raw current before the low-pass, samples (odd,
  /// 1 = off, at most kMaxMedianSamples). At hundreds of Hz the low-pass spreads a one-sample
  /// glitch over several samples of steep slope, so the consecutive-sample rule alone no longer
  /// rejects it; a median of 3 removes any one-sample spike for one sample of delay.
  int median_samples = 3;
  /// -3 dB cutoff of the 2nd-order Butterworth low-pass on the current, Hz; < sample_rate_hz / 2.
  double cutoff_hz = 15.0;
  /// Time after motion start before the baseline begins, s: keeps the start transient (breakaway
  /// friction, acceleration, the velocity loop settling) out of the baseline statistics.
  double settle_s = 0.2;
  /// Length of the baseline window, s (at least kMinBaselineSamples samples).
  double baseline_s = 0.5;
  /// Threshold = mu + k sigma; the paper's value is 4.
  double k = 4.0;
  /// Contact when the slope exceeds the threshold on more than this many consecutive samples
  /// (3, as in the paper: detection on the 4th).
  int consecutive = 3;
  /// Median and 1.4826 MAD of the baseline slope instead of mean and standard deviation, so a
  /// spike inside the baseline cannot inflate the threshold.
  bool robust = false;
  /// |velocity| above this is motion, rad/s. Feed the goal (commanded) velocity: the present
  /// velocity drops when the tentacle stalls on the object, which would end the motion.
  double motion_threshold_rad_s = 0.05;
  /// Lower bound on sigma, mA/s, so a perfectly flat baseline (a stuck or coarsely quantised
  /// reading) cannot put the threshold on the mean, where one 2.69 mA step would trip it.
  double min_sigma_ma_s = 30.0;
  /// Multiply the slope by the sign of the motion, so a rising load is a positive slope in both
  /// directions (the XM430's Present Current is signed and follows the torque).
  bool directional = true;
  /// Take out the part of the slope the motion itself explains (not in the paper). The present
  /// velocity fed to Update() (or the velocity, without one) goes through the same low-pass as
  /// the current; over the baseline window the
  /// current's slope is fitted by least squares as beta * (the velocity's slope) + gamma * (its
  /// second derivative), i.e. friction and inertia, and from then on the residual slope is what
  /// is compared with mu + k sigma (mu and sigma of the residual). A user whose speed wanders
  /// then no longer looks like a load, and the threshold can sit much lower (docs/detection.md).
  bool motion_compensation = false;
};

/// Longest running median on the raw current.
inline constexpr int kMaxMedianSamples = 7;
/// Fewest baseline samples accepted: fewer give no usable sigma.
inline constexpr int kMinBaselineSamples = 10;
/// Most samples for the baseline or the settling time (bounds the buffer and the counters).
inline constexpr int kMaxWindowSamples = 1 << 20;
/// Motion compensation keeps its fit only when, fitted on either half of the baseline window,
/// it takes at least this share of the slope's variance out of the other half.
inline constexpr double kMinExplainedVariance = 0.2;
/// Scale from the median absolute deviation to sigma for normally distributed data.
inline constexpr double kMadToSigma = 1.4826;

/// Returns an empty string when `config` is usable, otherwise one message naming the field
/// ("cutoff_hz: 300 is not below the Nyquist frequency 250 Hz").
std::string ValidateConfig(const ContactDetectorConfig& config);

/// One detected contact. Slopes and statistics in mA/s, directed (see `directional`).
struct Detection {
  double t_s = 0.0;             ///< time of the sample that completed the run
  double slope_ma_s = 0.0;      ///< slope at that sample
  double threshold_ma_s = 0.0;  ///< mu + k sigma of this motion
  double mean_ma_s = 0.0;       ///< mu: mean (or median, robust) of the baseline slope
  double std_ma_s = 0.0;        ///< sigma: standard deviation (or 1.4826 MAD), after the floor
  double filtered_ma = 0.0;     ///< filtered current at that sample
  double motion_start_s = 0.0;  ///< time of the first sample of this motion
  /// With motion_compensation: the fitted gains (mA/s per rad/s^2, mA/s per rad/s^3); slope_ma_s
  /// is then the residual slope. 0 without.
  double velocity_gain = 0.0;
  double acceleration_gain = 0.0;
};

/// Where the detector is within the current motion.
enum class Phase : std::uint8_t {
  kIdle,      ///< not moving (|velocity| <= motion_threshold_rad_s)
  kSettling,  ///< moving, inside settle_s
  kBaseline,  ///< collecting the baseline slope statistics
  kArmed,     ///< comparing the slope with the threshold
  kDetected,  ///< contact reported; silent until the motion stops or reverses
};

const char* PhaseName(Phase phase);

class ContactDetector {
 public:
  /// Throws std::invalid_argument with ValidateConfig()'s message when the config is bad.
  explicit ContactDetector(const ContactDetectorConfig& config);

  /// Processes one sample: `t_s` the sample time (only reported, the rate comes from the
  /// config), `current_ma` the motor current, mA, `velocity_rad_s` the goal or present velocity.
  /// Returns the detection when this sample completes one (at most once per motion).
  ///
  /// A motion starts when |velocity| rises above the motion threshold and ends (detector reset)
  /// when it falls to or below it or changes sign; a sign change starts a new motion at once.
  ///
  /// A sample with a non-finite current or velocity is invalid: the filter is fed the last valid
  /// current (the time base stays uniform and nothing non-finite enters the state), the motion
  /// state is kept, the sample is left out of the baseline and it breaks a run above threshold.
  std::optional<Detection> Update(double t_s, double current_ma, double velocity_rad_s) noexcept;
  /// The same, with the servo's present velocity for motion_compensation: the current follows
  /// how the motor really moves, which lags the goal (profile acceleration, the velocity loop).
  /// `velocity_rad_s` (the goal) still decides what a motion is. Without compensation the
  /// present velocity is ignored; with it, a non-finite one makes the sample invalid.
  std::optional<Detection> Update(double t_s, double current_ma, double velocity_rad_s,
                                  double present_velocity_rad_s) noexcept;

  /// Forgets everything, including the filter state, as if newly constructed.
  void Reset() noexcept;

  const ContactDetectorConfig& config() const { return config_; }
  Phase phase() const { return phase_; }
  /// Filtered current of the last sample, mA (NaN before the first valid sample).
  double filtered_ma() const { return filtered_ma_; }
  /// Directed slope of the last sample, mA/s (0 until two samples were filtered).
  double slope_ma_s() const { return slope_ma_s_; }
  /// The slope compared with the threshold: slope_ma_s(), or with motion_compensation the
  /// residual once armed.
  double compared_ma_s() const { return compared_ma_s_; }
  /// Gains of the motion fit of the current motion (0 until armed, or without compensation).
  double velocity_gain() const { return velocity_gain_; }
  double acceleration_gain() const { return acceleration_gain_; }
  /// Baseline statistics and threshold of the current motion, mA/s; NaN until armed.
  double mean_ma_s() const { return mean_ma_s_; }
  double std_ma_s() const { return std_ma_s_; }
  double threshold_ma_s() const { return threshold_ma_s_; }
  /// Consecutive samples above the threshold so far.
  int run_length() const { return run_; }
  /// Invalid (non-finite) samples seen since construction or Reset().
  std::int64_t invalid_samples() const { return invalid_samples_; }
  /// Motions started since construction or Reset().
  std::int64_t motions() const { return motions_; }
  int settle_samples() const { return settle_samples_; }
  int baseline_samples() const { return static_cast<int>(baseline_.size()); }

 private:
  double Despike(double current_ma) noexcept;
  void StartMotion(int direction, double t_s) noexcept;
  void EndMotion() noexcept;
  void FinishBaseline() noexcept;
  void FitMotion(std::size_t n) noexcept;  // velocity_gain_, acceleration_gain_ over the baseline
  void StepVelocity(double velocity_rad_s, double sign) noexcept;
  double Median(std::size_t n) noexcept;  // of scratch_[0, n), reorders it

  ContactDetectorConfig config_;
  ButterworthLowPass filter_;
  ButterworthLowPass velocity_filter_;  // the same low-pass, on the velocity (compensation)
  std::array<double, kMaxMedianSamples> median_ring_{};  // last median_samples raw currents
  std::size_t median_next_ = 0;
  int settle_samples_ = 0;
  std::vector<double> baseline_;  // slopes of the baseline window, sized at construction
  std::vector<double> baseline_dv_;  // the velocity's slope and its derivative over the window
  std::vector<double> baseline_da_;  // (motion compensation only; empty otherwise)
  std::vector<double> scratch_;   // for the median and the MAD, sized at construction

  Phase phase_ = Phase::kIdle;
  bool primed_ = false;
  double last_current_ma_ = 0.0;
  double filtered_ma_ = std::numeric_limits<double>::quiet_NaN();
  double slope_ma_s_ = 0.0;
  double compared_ma_s_ = 0.0;
  double filtered_velocity_ = 0.0;
  double dv_ = 0.0;  // directed slope of the filtered velocity, rad/s^2
  double da_ = 0.0;  // its derivative, rad/s^3
  double velocity_gain_ = 0.0;
  double acceleration_gain_ = 0.0;
  double last_velocity_rad_s_ = 0.0;
  int direction_ = 0;
  int settle_left_ = 0;
  std::size_t baseline_count_ = 0;
  double mean_ma_s_ = std::numeric_limits<double>::quiet_NaN();
  double std_ma_s_ = std::numeric_limits<double>::quiet_NaN();
  double threshold_ma_s_ = std::numeric_limits<double>::quiet_NaN();
  int run_ = 0;
  double motion_start_s_ = 0.0;
  std::int64_t invalid_samples_ = 0;
  std::int64_t motions_ = 0;
};

}  // namespace tentacle::detection
