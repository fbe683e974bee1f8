// A cascade of second-order sections with a fixed capacity, so a filter of any supported order
// lives inside its owner (no heap, no growth) and filters one sample in a tight loop. Also the
// analytic frequency response of a section and of a cascade, which the tests compare against
// the gain measured with sinusoids.
#pragma once

#include <array>
#include <complex>
#include <cstddef>

#include "tentacle/dsp/biquad.h"

namespace tentacle::dsp {

class SosCascade {
 public:
  /// Enough for an order-8 high-pass (4 sections), an order-8 low-pass (4) and 8 notches.
  static constexpr std::size_t kMaxSections = 16;

  SosCascade() = default;

  /// Adds a section at the end (it filters after the existing ones). Throws std::length_error
  /// when the cascade is full. Not for the per-sample path.
  void Append(const BiquadCoefficients& coefficients);
  /// Adds every section of `other`, in order, with its coefficients (not its state).
  void Append(const SosCascade& other);

  /// Filters one sample through every section; causal, no allocation.
  double Process(double x) noexcept {
    for (std::size_t i = 0; i < size_; ++i) x = sections_[i].Process(x);
    return x;
  }

  /// Clears the state of every section.
  void Reset() noexcept;
  /// Zeroes state values below `threshold` in magnitude (see Biquad::FlushTinyState).
  void FlushTinyState(double threshold) noexcept;

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const Biquad& section(std::size_t i) const { return sections_.at(i); }

 private:
  std::array<Biquad, kMaxSections> sections_{};
  std::size_t size_ = 0;
};

/// H(e^{jw}) of one section at `frequency_hz` for a sampling rate of `sample_rate_hz`.
std::complex<double> FrequencyResponse(const BiquadCoefficients& c, double frequency_hz,
                                       double sample_rate_hz);

/// The product of the responses of every section of `cascade`.
std::complex<double> FrequencyResponse(const SosCascade& cascade, double frequency_hz,
                                       double sample_rate_hz);

/// 20 log10 |H| in dB; -inf for an exact zero of the response.
double GainDb(std::complex<double> response);

}  // namespace tentacle::dsp
