// One second-order IIR section in transposed direct form II, the building block of every filter
// in the EMG chain. TDF-II keeps two state values per section and, in double precision, stays
// well conditioned for the pole radii the chain uses (down to a 20 Hz high-pass at 10 kHz).
#pragma once

#include <cmath>

namespace tentacle::dsp {

/// Normalised coefficients (a0 == 1) of
///   H(z) = (b0 + b1 z^-1 + b2 z^-2) / (1 + a1 z^-1 + a2 z^-2).
/// A first-order section has b2 == a2 == 0.
struct BiquadCoefficients {
  double b0 = 1.0;
  double b1 = 0.0;
  double b2 = 0.0;
  double a1 = 0.0;
  double a2 = 0.0;
};

class Biquad {
 public:
  Biquad() = default;
  explicit Biquad(const BiquadCoefficients& coefficients) : c_(coefficients) {}

  /// Filters one sample; causal, constant time, no allocation.
  double Process(double x) noexcept {
    const double y = c_.b0 * x + s1_;
    s1_ = c_.b1 * x - c_.a1 * y + s2_;
    s2_ = c_.b2 * x - c_.a2 * y;
    return y;
  }

  /// Clears the state (as if every past input were zero).
  void Reset() noexcept {
    s1_ = 0.0;
    s2_ = 0.0;
  }

  /// Replaces state values below `threshold` in magnitude by zero. Called now and then by the
  /// owner: with an exactly constant input the states decay into subnormal numbers, which cost
  /// a hundred cycles per operation on x86.
  void FlushTinyState(double threshold) noexcept {
    if (std::fabs(s1_) < threshold) s1_ = 0.0;
    if (std::fabs(s2_) < threshold) s2_ = 0.0;
  }

  const BiquadCoefficients& coefficients() const { return c_; }
  double state1() const { return s1_; }
  double state2() const { return s2_; }

 private:
  BiquadCoefficients c_;
  double s1_ = 0.0;
  double s2_ = 0.0;
};

}  // namespace tentacle::dsp
