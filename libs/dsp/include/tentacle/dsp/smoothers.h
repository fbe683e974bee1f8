// The two smoothers of the EMG chain: a one-pole (exponential) low-pass, used for the centring
// mean, and a moving RMS over a window of samples. Both are causal and allocation-free per
// sample; the RMS ring is sized once, at construction, and never grows.
#pragma once

#include <cstddef>
#include <vector>

namespace tentacle::dsp {

/// y[n] = y[n-1] + alpha (x[n] - y[n-1]), alpha = 1 - exp(-1 / (time_constant_s * fs)): the
/// step response reaches 1 - 1/e after time_constant_s.
class OnePoleLowPass {
 public:
  /// Throws std::invalid_argument unless both arguments are finite and positive.
  OnePoleLowPass(double time_constant_s, double sample_rate_hz);

  double Process(double x) noexcept {
    y_ += alpha_ * (x - y_);
    return y_;
  }
  /// Sets the output (and so the state) to `value`, e.g. to the first sample of a stream.
  void Reset(double value) noexcept { y_ = value; }
  double value() const { return y_; }
  double alpha() const { return alpha_; }

 private:
  double alpha_;
  double y_ = 0.0;
};

/// Root mean square of the last `window_samples` inputs (inputs before the first one count as
/// zero). The running sum of squares is replaced, once per window, by a sum accumulated only
/// from additions since the last wrap, so rounding errors never build up over hours.
class MovingRms {
 public:
  /// Largest window accepted (65.5 s at 1 kHz, 6.5 s at 10 kHz).
  static constexpr std::size_t kMaxWindowSamples = 65536;

  /// Throws std::invalid_argument unless 1 <= window_samples <= kMaxWindowSamples.
  explicit MovingRms(std::size_t window_samples);

  double Process(double x) noexcept;
  void Reset() noexcept;
  std::size_t window_samples() const { return squares_.size(); }

 private:
  std::vector<double> squares_;  // sized once in the constructor
  std::size_t next_ = 0;
  double sum_ = 0.0;    // sum of squares over the ring (running)
  double fresh_ = 0.0;  // sum of the squares written since next_ last wrapped to 0
};

}  // namespace tentacle::dsp
