// Least-squares fit of a sinusoid of known frequency to a block of samples: how the tests (and
// anyone checking a filter on a bench) measure the gain and phase a filter gives a sinusoid,
// without needing an integer number of periods in the block. Offline; not for the hot path.
#pragma once

#include <cstddef>

namespace tentacle::dsp {

/// samples[i] ~= offset + amplitude * sin(2 pi f (first_index + i) / fs + phase_rad).
struct SineFit {
  double amplitude = 0.0;  ///< same unit as the samples, >= 0
  double phase_rad = 0.0;  ///< in (-pi, pi]
  double offset = 0.0;     ///< same unit as the samples
  double residual_rms = 0.0;
};

/// Fits `count` samples (count >= 3) at `frequency_hz` (0 < f < fs / 2). `first_index` is the
/// sample index of samples[0] in the stream, so phases of different blocks are comparable.
/// Throws std::invalid_argument for impossible arguments.
SineFit FitSine(const double* samples, std::size_t count, double frequency_hz,
                double sample_rate_hz, std::size_t first_index = 0);

}  // namespace tentacle::dsp
