// Second-order Butterworth low-pass filter for one scalar stream. The design and the section are
// libs/dsp's (DesignButterworthLowPass(2, ...): bilinear transform with frequency prewarping, so
// the -3 dB point sits exactly at the requested cutoff whatever the rate; a transposed direct
// form II Biquad); this class adds the priming the detector needs. Second order rather than one
// pole because the detector differentiates the output: differentiation adds +20 dB/decade, and
// only a -40 dB/decade roll-off leaves the slope's noise band-limited (after a one-pole filter
// the slope noise is dominated by the band near Nyquist).
#pragma once

#include "tentacle/dsp/biquad.h"

namespace tentacle::detection {

class ButterworthLowPass {
 public:
  /// Requires 0 < cutoff_hz < sample_rate_hz / 2 (callers validate, see ContactDetectorConfig;
  /// the dsp design throws std::invalid_argument otherwise).
  ButterworthLowPass(double cutoff_hz, double sample_rate_hz);

  /// Puts the filter in the steady state of a constant input `x`, so the first output equals the
  /// first input instead of rising from zero (no start-up transient that looks like a slope).
  void Prime(double x) noexcept {
    // By linearity the primed filter's output is x plus the response of the filter at rest to
    // the input minus x (the DC gain is 1), so the section starts from rest on the difference.
    offset_ = x;
    section_.Reset();
  }

  /// Filters one sample (same unit in and out); no allocation.
  double Step(double x) noexcept { return offset_ + section_.Process(x - offset_); }

  const dsp::BiquadCoefficients& coefficients() const { return section_.coefficients(); }

 private:
  dsp::Biquad section_;
  double offset_ = 0.0;  // the input the filter was primed with
};

}  // namespace tentacle::detection
