// Second-order IIR sections designed in code by the bilinear transform (with pre-warping), for
// shaping the synthetic sEMG spectrum: Butterworth low/high-pass of any even order as a cascade
// of biquads. Direct form II transposed in double: at 1 kHz and these cut-offs it is stable and
// its rounding is far below one ADC count.
#pragma once

#include <complex>

namespace tentacle::board {

struct Biquad {
  // y = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2) x
  double b0 = 1.0, b1 = 0.0, b2 = 0.0, a1 = 0.0, a2 = 0.0;
  double z1 = 0.0, z2 = 0.0;  // state

  double Process(double x) {
    const double y = b0 * x + z1;
    z1 = b1 * x - a1 * y + z2;
    z2 = b2 * x - a2 * y;
    return y;
  }
  void ResetState() { z1 = z2 = 0.0; }
  /// |H| at `frequency_hz` for a sample rate of `sample_rate_hz`.
  double GainAt(double frequency_hz, double sample_rate_hz) const;
};

/// Low-pass section with quality factor `q` (1/sqrt(2): a 2nd-order Butterworth; 0.5: two equal
/// real poles). Requires 0 < cutoff_hz < sample_rate_hz / 2.
Biquad DesignLowPass(double cutoff_hz, double sample_rate_hz, double q);
/// High-pass counterpart of DesignLowPass.
Biquad DesignHighPass(double cutoff_hz, double sample_rate_hz, double q);
/// Q of section `index` (0-based) of an order-`order` Butterworth cascade (order even):
/// 1 / (2 sin((2k + 1) pi / (2 order))).
double ButterworthQ(int order, int index);

}  // namespace tentacle::board
