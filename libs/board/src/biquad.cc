// Bilinear-transform design of low- and high-pass biquads.
#include "tentacle/board/biquad.h"

#include <cmath>

namespace tentacle::board {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Prototype H(s) = w^2 / (s^2 + (w/q) s + w^2) (low) or s^2 / (...) (high), with s mapped by
// the bilinear transform and w pre-warped so the cut-off lands exactly at cutoff_hz.
Biquad Design(double cutoff_hz, double sample_rate_hz, double q, bool high) {
  const double k = std::tan(kPi * cutoff_hz / sample_rate_hz);
  const double norm = 1.0 / (1.0 + k / q + k * k);
  Biquad section;
  if (high) {
    section.b0 = norm;
    section.b1 = -2.0 * norm;
    section.b2 = norm;
  } else {
    section.b0 = k * k * norm;
    section.b1 = 2.0 * k * k * norm;
    section.b2 = k * k * norm;
  }
  section.a1 = 2.0 * (k * k - 1.0) * norm;
  section.a2 = (1.0 - k / q + k * k) * norm;
  return section;
}

}  // namespace

double Biquad::GainAt(double frequency_hz, double sample_rate_hz) const {
  const std::complex<double> z_inv = std::polar(1.0, -2.0 * kPi * frequency_hz / sample_rate_hz);
  const std::complex<double> num = b0 + z_inv * (b1 + z_inv * b2);
  const std::complex<double> den = 1.0 + z_inv * (a1 + z_inv * a2);
  return std::abs(num / den);
}

Biquad DesignLowPass(double cutoff_hz, double sample_rate_hz, double q) {
  return Design(cutoff_hz, sample_rate_hz, q, false);
}

Biquad DesignHighPass(double cutoff_hz, double sample_rate_hz, double q) {
  return Design(cutoff_hz, sample_rate_hz, q, true);
}

double ButterworthQ(int order, int index) {
  return 1.0 / (2.0 * std::sin((2.0 * index + 1.0) * kPi / (2.0 * order)));
}

}  // namespace tentacle::board
