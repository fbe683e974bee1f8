// Sensorless contact detection on one servo's motor current (the paper's "Sensorless Object
// Detection"): the current is cleared of isolated spikes by a short running median, low-pass
// filtered and differentiated, and contact is declared when the slope stays above an adaptive
// threshold mu + k sigma for more than `consecutive` grid steps. mu and sigma are statistics of
// the *slope* over a baseline window taken near the start of every motion, after a settling time,
// so each motion gets its own threshold.
//
// Time, not sample counts: the filter, the slope and every duration run on a uniform grid at
// sample_rate_hz laid on the samples' own times (the `t_s` of Update()), because on a loaded
// machine the rig's motor-state samples come with gaps of 5-30 ms and in bursts, and a rule
// counted in samples turns a gap into a steep slope or hides one. The running median of the
// readings stands for its middle reading's time; each new median advances the grid through every
// point up to that time + half a period, fed the linear interpolation from the previous median
// (this one's value beyond it), and every point runs one step of the detector. So uniform input
// gives one point per sample: the per-sample detector, bit for bit on the current (the present
// velocity, for motion compensation, is the middle reading's too); readings bunched within one
// period advance nothing (the newest value is used at the next point); and a gap (over
// kGapPeriods) is bridged in a straight line between means of kBridgeSamples medians on either
// side: its true average slope, without one reading's noise setting the level of the whole gap.
// The motion bookkeeping (start, stop, reversal) stays per real sample. A gap longer than
// max_gap_s re-primes the filters and ends the motion: the data across it are stale, and it
// bounds the work of one call.
//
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

/// Configuration. The defaults are the rig's (deploy/sim-rig/detection.txtpb holds only what
/// differs), so tentacle-detection without a config and tentacle-detect without flags agree; they
/// are argued in docs/detection.md. PaperRule() is the paper's plain rule, to compare with.
struct ContactDetectorConfig {
  /// Rate of the detector's time grid, Hz: the nominal rate of the samples (the actuation
  /// service's full bus cycle publishes each servo's state at 500 Hz). The filter is designed at
  /// it and every duration below is a number of grid points; the samples' own times place them
  /// on the grid.
  double sample_rate_hz = 500.0;
  /// Window of the running median applied to the raw current before the low-pass, samples (odd,
  /// 1 = off, at most kMaxMedianSamples; real samples, not grid points). At hundreds of Hz the
  /// low-pass spreads a one-sample glitch over several points of steep slope, so the
  /// consecutive rule alone no longer rejects it; a median of 3 removes any one-sample spike for
  /// one sample of delay.
  int median_samples = 3;
  /// -3 dB cutoff of the 2nd-order Butterworth low-pass on the current, Hz; < sample_rate_hz / 2.
  /// 3 Hz: with motion compensation the slope's noise, not the user's speed, sets sigma, and a
  /// slow filter keeps it at the floor (the paper's rule wants 15, see PaperRule()).
  double cutoff_hz = 3.0;
  /// Time after motion start before the baseline begins, s: keeps the start transient (breakaway
  /// friction, acceleration, the contraction's ramp, the 3 Hz filter settling) out of the baseline.
  double settle_s = 0.6;
  /// Length of the baseline window, s (at least kMinBaselineSamples grid points).
  double baseline_s = 0.4;
  /// Threshold = mu + k sigma; the paper's value is 4.
  double k = 4.0;
  /// Contact when the slope exceeds the threshold on more than this many consecutive grid points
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
  /// Take out the part of the slope the motion itself explains (not in the paper; on, because
  /// the rig's user speed wanders with the EMG). The present velocity fed to Update() (or the
  /// velocity, without one) goes through the same low-pass as the current; over the baseline
  /// window the current's slope is fitted by least squares as beta * (the velocity's slope) +
  /// gamma * (its second derivative), i.e. friction and inertia, and from then on the residual
  /// slope is what is compared with mu + k sigma (mu and sigma of the residual). A user whose
  /// speed wanders then no longer looks like a load, and the threshold can sit much lower
  /// (docs/detection.md).
  bool motion_compensation = true;
  /// Longest interval between two valid samples the grid is interpolated across, s (at least two
  /// grid periods). A longer gap re-primes the filters and ends the current motion (a new one
  /// starts with its own settling and baseline): a quarter second of missing data is stale, and
  /// the bound keeps one Update() to at most max_gap_s * sample_rate_hz grid steps.
  double max_gap_s = 0.25;
};

/// The paper's plain rule, for comparisons (docs/detection.md argues its values): no motion
/// compensation, a 15 Hz low-pass, 0.2 s settling and a 0.5 s baseline; the grid rate and
/// everything else as in the defaults.
ContactDetectorConfig PaperRule();

/// Longest running median on the raw current.
inline constexpr int kMaxMedianSamples = 7;
/// Fewest baseline grid points accepted: fewer give no usable sigma.
inline constexpr int kMinBaselineSamples = 10;
/// Most grid points for the baseline, the settling time or max_gap_s (bounds the buffer, the
/// counters and the work of one Update()).
inline constexpr int kMaxWindowSamples = 1 << 20;
/// Motion compensation keeps its fit only when, fitted on either half of the baseline window,
/// it takes at least this share of the slope's variance out of the other half.
inline constexpr double kMinExplainedVariance = 0.2;
/// Scale from the median absolute deviation to sigma for normally distributed data.
inline constexpr double kMadToSigma = 1.4826;
/// An interval between two medians longer than this many grid periods is a gap, bridged between
/// means of kBridgeSamples medians on either side (jitter of +-0.4 periods never is one).
inline constexpr double kGapPeriods = 2.5;
/// Medians averaged on either side of a gap. With the single reading at each end, that reading's
/// noise would set the level of the whole gap, and a 15 Hz low-pass, whose memory is shorter
/// than a 20 ms gap, turns it into a sustained slope (false contacts in the tests). The points
/// of a gap are stepped when its kBridgeSamples-th sample after it arrives.
inline constexpr std::size_t kBridgeSamples = 4;

/// Returns an empty string when `config` is usable, otherwise one message naming the field
/// ("cutoff_hz: 300 is not below the Nyquist frequency 250 Hz").
std::string ValidateConfig(const ContactDetectorConfig& config);

/// One detected contact. Slopes and statistics in mA/s, directed (see `directional`).
struct Detection {
  double t_s = 0.0;             ///< time of the real sample whose grid step completed the run
  double slope_ma_s = 0.0;      ///< slope at that grid point
  double threshold_ma_s = 0.0;  ///< mu + k sigma of this motion
  double mean_ma_s = 0.0;       ///< mu: mean (or median, robust) of the baseline slope
  double std_ma_s = 0.0;        ///< sigma: standard deviation (or 1.4826 MAD), after the floor
  double filtered_ma = 0.0;     ///< filtered current at that grid point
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

  /// Processes one sample: `t_s` the sample time, s (on the rig the bus read's time),
  /// `current_ma` the motor current, mA, `velocity_rad_s` the goal or present velocity. Returns
  /// the detection when one of the grid steps this sample completes finishes a run (at most once
  /// per motion).
  ///
  /// A motion starts when |velocity| rises above the motion threshold and ends (detector reset)
  /// when it falls to or below it or changes sign; a sign change starts a new motion at once.
  /// This is judged per sample: the grid points before this sample's own (the one nearest its
  /// median's time) are stepped in the motion as it was, then the motion is updated, then its
  /// own point is stepped. A contact within a gap is reported by the sample that completes the
  /// gap's bridge (kBridgeSamples after it).
  ///
  /// A time that does not increase (equal to or before the previous sample's) advances no grid
  /// point; only the motion bookkeeping sees the sample. A time more than max_gap_s after the
  /// last valid sample, or more than max_gap_s before the previous one (a clock step), re-primes
  /// the filters and ends the motion (gaps()).
  ///
  /// A sample with a non-finite current or velocity is invalid: the grid points up to it are fed
  /// the last valid current (nothing non-finite enters the state), the motion state is kept, the
  /// points are left out of the baseline and the sample breaks a run above threshold. A
  /// non-finite time is invalid too and advances nothing.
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
  /// Filtered current at the last grid point, mA (NaN before the first valid sample).
  double filtered_ma() const { return filtered_ma_; }
  /// Directed slope at the last grid point, mA/s (0 until two points were filtered).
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
  /// Consecutive grid points above the threshold so far.
  int run_length() const { return run_; }
  /// Invalid (non-finite) samples seen since construction or Reset().
  std::int64_t invalid_samples() const { return invalid_samples_; }
  /// Motions started since construction or Reset().
  std::int64_t motions() const { return motions_; }
  /// Gaps longer than max_gap_s (and clock steps back) that re-primed the detector.
  std::int64_t gaps() const { return gaps_; }
  /// Grid points stepped since construction or Reset() (one per sample at the nominal rate).
  std::int64_t grid_steps() const { return grid_steps_; }
  /// Settling time and baseline window, grid points.
  int settle_samples() const { return settle_samples_; }
  int baseline_samples() const { return static_cast<int>(baseline_.size()); }

 private:
  // A de-spiked current and the present velocity at the time they stand for: what the grid is
  // interpolated between.
  struct Point {
    double t_s = 0.0;
    double current_ma = 0.0;
    double velocity_rad_s = 0.0;
  };

  // The running median of the raw currents; the sample's time and present velocity go into rings
  // beside it, and the median stands for the middle sample's time and velocity.
  Point Despike(double t_s, double current_ma, double velocity_rad_s) noexcept;
  void Prime(double t_s, double current_ma, double present_velocity_rad_s) noexcept;
  void UpdateMotion(double t_s, double velocity_rad_s) noexcept;
  // Takes the next median to the grid, bridging a gap between local means (see the .cc).
  // This and the three below return true when a step completed a detection (in detection_).
  bool Feed(Point point, double t_s, bool valid, double velocity_rad_s) noexcept;
  void PushHistory(const Point& point) noexcept;
  Point HistoryMean() const noexcept;
  // Steps every grid point up to `limit_s`, fed the interpolation from anchor_ to `to` (`to`
  // beyond it); `judged` false: time passes, the points are not judged. A detection carries
  // `t_s`, the time of the sample being processed.
  bool AdvanceTo(double limit_s, double t_s, const Point& to, bool judged) noexcept;
  bool Step(double t_s, double value_ma, double velocity_rad_s, bool judged) noexcept;
  bool Judge(double t_s) noexcept;  // the phase machine on the new slope
  void StartMotion(int direction, double t_s) noexcept;
  void EndMotion() noexcept;
  void FinishBaseline() noexcept;
  void FitMotion(std::size_t n) noexcept;  // velocity_gain_, acceleration_gain_ over the baseline
  void StepVelocity(double velocity_rad_s, double sign) noexcept;
  double Median(std::size_t n) noexcept;  // of scratch_[0, n), reorders it

  ContactDetectorConfig config_;
  ButterworthLowPass filter_;
  ButterworthLowPass velocity_filter_;  // the same low-pass, on the velocity (compensation)
  std::array<double, kMaxMedianSamples> median_ring_{};       // last median_samples raw currents
  std::array<double, kMaxMedianSamples> median_time_ring_{};  // their times, s,
  std::array<double, kMaxMedianSamples> median_velocity_ring_{};  // and present velocities
  std::size_t median_next_ = 0;
  int settle_samples_ = 0;
  double period_s_ = 0.0;  // of the grid
  // Grid points one Update() may step (max_gap_s, plus margin).
  std::int64_t max_steps_ = 0;
  std::vector<double> baseline_;     // slopes of the baseline window, sized at construction
  std::vector<double> baseline_dv_;  // the velocity's slope and its derivative over the window
  std::vector<double> baseline_da_;  // (motion compensation only; empty otherwise)
  std::vector<double> scratch_;      // for the median and the MAD, sized at construction

  Phase phase_ = Phase::kIdle;
  bool primed_ = false;
  double last_current_ma_ = 0.0;  // raw, of the last valid sample
  double last_velocity_rad_s_ = 0.0;
  // The time grid: point n lies at grid_origin_s_ + n / sample_rate_hz; grid_next_ is the first
  // point not yet stepped; anchor_ is the median the interpolation to the next one starts from.
  double grid_origin_s_ = 0.0;
  std::int64_t grid_next_ = 0;
  Point anchor_;
  double last_point_t_s_ = 0.0;  // time of the last single median, for kGapPeriods
  double last_t_s_ = 0.0;        // latest finite time seen (meaningful once have_time_)
  double last_valid_t_s_ = 0.0;  // time of the last valid sample, for max_gap_s
  bool have_time_ = false;
  // The last kBridgeSamples medians, and a gap's bridge while its medians after it come in.
  std::array<Point, kBridgeSamples> history_{};
  std::size_t history_count_ = 0;
  std::size_t history_next_ = 0;
  bool bridging_ = false;
  bool bridge_judged_ = true;  // false once a lost reading is among the medians after the gap
  Point bridge_start_;
  Point bridge_sum_;
  std::size_t bridge_count_ = 0;
  double filtered_ma_ = std::numeric_limits<double>::quiet_NaN();
  double slope_ma_s_ = 0.0;
  double compared_ma_s_ = 0.0;
  double filtered_velocity_ = 0.0;
  double dv_ = 0.0;  // directed slope of the filtered velocity, rad/s^2
  double da_ = 0.0;  // its derivative, rad/s^3
  double velocity_gain_ = 0.0;
  double acceleration_gain_ = 0.0;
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
  std::int64_t gaps_ = 0;
  std::int64_t grid_steps_ = 0;
  Detection detection_;  // the last one completed, filled by Judge()
};

}  // namespace tentacle::detection
