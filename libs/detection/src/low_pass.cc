// Bilinear-transform design of the second-order Butterworth low-pass.
#include "tentacle/detection/low_pass.h"

#include <cmath>

namespace tentacle::detection {

BiquadCoefficients DesignButterworthLowPass(double cutoff_hz, double sample_rate_hz) {
  constexpr double kPi = 3.14159265358979323846;
  constexpr double kSqrt2 = 1.41421356237309504880;
  // Prewarping: the analogue prototype's cutoff K = tan(pi fc / fs) maps to exactly fc after the
  // bilinear transform (without it a 15 Hz design at 500 Hz would land about 0.3 % low, and far
  // lower as fc approaches Nyquist).
  const double k = std::tan(kPi * cutoff_hz / sample_rate_hz);
  const double k2 = k * k;
  const double norm = 1.0 / (1.0 + kSqrt2 * k + k2);
  BiquadCoefficients c;
  c.b0 = k2 * norm;
  c.b1 = 2.0 * c.b0;
  c.b2 = c.b0;
  c.a1 = 2.0 * (k2 - 1.0) * norm;
  c.a2 = (1.0 - kSqrt2 * k + k2) * norm;
  return c;
}

ButterworthLowPass::ButterworthLowPass(double cutoff_hz, double sample_rate_hz)
    : c_(DesignButterworthLowPass(cutoff_hz, sample_rate_hz)) {}

void ButterworthLowPass::Prime(double x) noexcept {
  // Steady state of the transposed form for y = x (unity DC gain: b0 + b1 + b2 = 1 + a1 + a2).
  s2_ = (c_.b2 - c_.a2) * x;
  s1_ = (c_.b1 - c_.a1) * x + s2_;
}

}  // namespace tentacle::detection
