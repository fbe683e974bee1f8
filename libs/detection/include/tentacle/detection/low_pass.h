// Second-order Butterworth low-pass filter for one scalar stream, designed at run time for the
// sample rate by the bilinear transform with frequency prewarping, so the -3 dB point sits exactly
// at the requested cutoff whatever the rate. Second order rather than one pole because the
// detector differentiates the output: differentiation adds +20 dB/decade, and only a -40 dB/decade
// roll-off leaves the slope's noise band-limited (after a one-pole filter the slope noise is
// dominated by the band near Nyquist).
#pragma once

namespace tentacle::detection {

/// Coefficients of a normalised biquad: y = b0 x + b1 x[-1] + b2 x[-2] - a1 y[-1] - a2 y[-2].
struct BiquadCoefficients {
  double b0 = 1.0;
  double b1 = 0.0;
  double b2 = 0.0;
  double a1 = 0.0;
  double a2 = 0.0;
};

/// Butterworth (Q = 1/sqrt 2) low-pass coefficients for `cutoff_hz` at `sample_rate_hz`.
/// Requires 0 < cutoff_hz < sample_rate_hz / 2 (callers validate; see ContactDetectorConfig).
BiquadCoefficients DesignButterworthLowPass(double cutoff_hz, double sample_rate_hz);

/// The filter state, transposed direct form II (two state variables, no allocation).
class ButterworthLowPass {
 public:
  ButterworthLowPass(double cutoff_hz, double sample_rate_hz);

  /// Sets the state to the steady state of a constant input `x`, so the first output equals the
  /// first input instead of rising from zero (no start-up transient that looks like a slope).
  void Prime(double x) noexcept;

  /// Filters one sample (same unit in and out).
  double Step(double x) noexcept {
    const double y = c_.b0 * x + s1_;
    s1_ = c_.b1 * x - c_.a1 * y + s2_;
    s2_ = c_.b2 * x - c_.a2 * y;
    return y;
  }

  const BiquadCoefficients& coefficients() const { return c_; }

 private:
  BiquadCoefficients c_;
  double s1_ = 0.0;
  double s2_ = 0.0;
};

}  // namespace tentacle::detection
