// Filter design in code, for whatever rate and order the configuration asks: Butterworth low- and
// high-pass filters as second-order sections (analog prototype, bilinear transform prewarped at
// the cutoff, so the -3 dB point lands exactly on cutoff_hz at any rate) and a second-order notch
// (the analog notch through the same prewarped bilinear transform). Impossible designs throw
// std::invalid_argument naming the parameter.
#pragma once

#include "tentacle/dsp/biquad.h"
#include "tentacle/dsp/sos_cascade.h"

namespace tentacle::dsp {

/// Highest Butterworth order the designs accept (4 sections).
inline constexpr int kMaxButterworthOrder = 8;

/// Butterworth low-pass of `order` (1..kMaxButterworthOrder), -3 dB at `cutoff_hz`
/// (0 < cutoff_hz < sample_rate_hz / 2). DC gain exactly 1, zero gain at Nyquist.
/// An odd order has one first-order section (the last one).
SosCascade DesignButterworthLowPass(int order, double cutoff_hz, double sample_rate_hz);

/// Butterworth high-pass; same conventions. Zero gain at DC, gain 1 at Nyquist.
SosCascade DesignButterworthHighPass(int order, double cutoff_hz, double sample_rate_hz);

/// Second-order notch with zeros on the unit circle at `notch_hz` (0 < notch_hz < Nyquist) and
/// quality factor `q` = notch_hz / (-3 dB bandwidth), exact for the digital filter at any rate
/// (q > 0 and notch_hz / q below Nyquist). Gain 1 at DC and at Nyquist.
BiquadCoefficients DesignNotch(double notch_hz, double q, double sample_rate_hz);

/// Throws std::invalid_argument unless `sample_rate_hz` is finite and positive; `who` prefixes
/// the message ("DesignNotch: sample_rate_hz = -1 must be finite and positive").
void CheckSampleRate(const char* who, double sample_rate_hz);

/// Throws std::invalid_argument unless 0 < `frequency_hz` < sample_rate_hz / 2; the message names
/// `parameter`.
void CheckBelowNyquist(const char* who, const char* parameter, double frequency_hz,
                       double sample_rate_hz);

}  // namespace tentacle::dsp
