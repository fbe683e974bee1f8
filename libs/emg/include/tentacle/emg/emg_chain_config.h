// Configuration of the per-channel EMG chain (centring, high-pass, low-pass, mains notch,
// full-wave rectification, envelope): a plain struct with the defaults docs/emg.md justifies,
// and Validate(), which rejects any design that cannot be built at the configured rate.
#pragma once

#include <optional>
#include <string>

namespace tentacle::emg {

/// How the envelope is taken from the filtered signal.
enum class EnvelopeKind {
  kLowPass,    ///< Butterworth low-pass of the rectified signal
  kMovingRms,  ///< root mean square over a sliding window of the filtered signal
};

/// "lowpass" or "rms".
const char* ToString(EnvelopeKind kind);
/// Inverse of ToString; std::nullopt for anything else.
std::optional<EnvelopeKind> ParseEnvelopeKind(const std::string& text);

struct EmgChainConfig {
  /// Sampling rate of the raw signal, Hz.
  double sample_rate_hz = 1000.0;
  /// Time constant of the running mean subtracted first (centring), s. The mean starts at the
  /// first sample, so a stream that starts at an ADC offset of 2000 counts does not kick the
  /// high-pass.
  double centring_time_constant_s = 1.0;
  /// Butterworth high-pass: -3 dB frequency, Hz, and order (1..8).
  double highpass_hz = 20.0;
  int highpass_order = 4;
  /// Butterworth low-pass: -3 dB frequency, Hz (above highpass_hz, below Nyquist), order (1..8).
  double lowpass_hz = 450.0;
  int lowpass_order = 4;
  /// Mains notch: on/off, frequency (60 or 50 Hz), quality factor (notch_hz / -3 dB bandwidth),
  /// and how many notches (1: the fundamental only; 3: also 2 and 3 times notch_hz).
  bool notch_enabled = true;
  double notch_hz = 60.0;
  double notch_q = 20.0;
  int notch_harmonics = 1;
  /// Envelope: the kind, then the parameters of each kind. The 100 ms moving RMS is the default
  /// because, of the candidates measured (docs/emg.md), it has the shortest delay for its ripple.
  EnvelopeKind envelope = EnvelopeKind::kMovingRms;
  double envelope_lowpass_hz = 5.0;
  int envelope_lowpass_order = 2;
  double envelope_rms_window_ms = 100.0;
  /// More consecutive non-finite input samples than this (ms of samples) reset the chain; fewer
  /// are skipped with the state held. 0 resets on the first one.
  double invalid_reset_ms = 50.0;

  /// Throws std::invalid_argument naming the first field that makes the chain impossible
  /// ("EmgChainConfig: lowpass_hz = 600 Hz must be above 0 and below the Nyquist ...").
  void Validate() const;

  /// Samples of the RMS window at this rate (rounded, at least 1).
  int RmsWindowSamples() const;
  /// Samples of invalid_reset_ms at this rate (rounded down).
  int InvalidResetSamples() const;
};

}  // namespace tentacle::emg
