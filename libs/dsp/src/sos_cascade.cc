// Fixed-capacity SOS cascade and the evaluation of its frequency response.
#include "tentacle/dsp/sos_cascade.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace tentacle::dsp {

void SosCascade::Append(const BiquadCoefficients& coefficients) {
  if (size_ >= kMaxSections) {
    throw std::length_error("SosCascade: more than " + std::to_string(kMaxSections) + " sections");
  }
  sections_[size_++] = Biquad(coefficients);
}

void SosCascade::Append(const SosCascade& other) {
  if (size_ + other.size_ > kMaxSections) {
    throw std::length_error("SosCascade: more than " + std::to_string(kMaxSections) + " sections");
  }
  for (std::size_t i = 0; i < other.size_; ++i) Append(other.sections_[i].coefficients());
}

void SosCascade::Reset() noexcept {
  for (std::size_t i = 0; i < size_; ++i) sections_[i].Reset();
}

void SosCascade::FlushTinyState(double threshold) noexcept {
  for (std::size_t i = 0; i < size_; ++i) sections_[i].FlushTinyState(threshold);
}

std::complex<double> FrequencyResponse(const BiquadCoefficients& c, double frequency_hz,
                                       double sample_rate_hz) {
  const double w = 2.0 * M_PI * frequency_hz / sample_rate_hz;
  const std::complex<double> z1 = std::polar(1.0, -w);  // z^-1 on the unit circle
  const std::complex<double> z2 = z1 * z1;
  const std::complex<double> numerator = c.b0 + c.b1 * z1 + c.b2 * z2;
  const std::complex<double> denominator = 1.0 + c.a1 * z1 + c.a2 * z2;
  return numerator / denominator;
}

std::complex<double> FrequencyResponse(const SosCascade& cascade, double frequency_hz,
                                       double sample_rate_hz) {
  std::complex<double> h = 1.0;
  for (std::size_t i = 0; i < cascade.size(); ++i) {
    h *= FrequencyResponse(cascade.section(i).coefficients(), frequency_hz, sample_rate_hz);
  }
  return h;
}

double GainDb(std::complex<double> response) {
  const double magnitude = std::abs(response);
  if (magnitude == 0.0) return -std::numeric_limits<double>::infinity();
  return 20.0 * std::log10(magnitude);
}

}  // namespace tentacle::dsp
