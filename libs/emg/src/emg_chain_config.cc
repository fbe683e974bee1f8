// Validation of the EMG chain configuration.
#include "tentacle/emg/emg_chain_config.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "tentacle/dsp/filter_design.h"
#include "tentacle/dsp/smoothers.h"

namespace tentacle::emg {

namespace {

constexpr const char* kWho = "EmgChainConfig";

std::string Number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

[[noreturn]] void Reject(const std::string& what) {
  throw std::invalid_argument(std::string(kWho) + ": " + what);
}

void CheckOrder(const char* field, int order) {
  if (order < 1 || order > dsp::kMaxButterworthOrder) {
    Reject(std::string(field) + " = " + std::to_string(order) + " must be in 1.." +
           std::to_string(dsp::kMaxButterworthOrder));
  }
}

void CheckPositive(const char* field, double value, const char* unit) {
  if (!(std::isfinite(value) && value > 0.0)) {
    Reject(std::string(field) + " = " + Number(value) + unit + " must be finite and positive");
  }
}

}  // namespace

const char* ToString(EnvelopeKind kind) {
  switch (kind) {
    case EnvelopeKind::kLowPass:
      return "lowpass";
    case EnvelopeKind::kMovingRms:
      return "rms";
  }
  return "?";
}

std::optional<EnvelopeKind> ParseEnvelopeKind(const std::string& text) {
  if (text == "lowpass") return EnvelopeKind::kLowPass;
  if (text == "rms") return EnvelopeKind::kMovingRms;
  return std::nullopt;
}

int EmgChainConfig::RmsWindowSamples() const {
  const double samples = std::round(envelope_rms_window_ms * 1e-3 * sample_rate_hz);
  if (!(samples >= 1.0)) return 1;
  if (samples > 1e9) return 1'000'000'000;
  return static_cast<int>(samples);
}

int EmgChainConfig::InvalidResetSamples() const {
  const double samples = std::floor(invalid_reset_ms * 1e-3 * sample_rate_hz);
  if (!(samples >= 0.0)) return 0;
  if (samples > 1e9) return 1'000'000'000;
  return static_cast<int>(samples);
}

void EmgChainConfig::Validate() const {
  dsp::CheckSampleRate(kWho, sample_rate_hz);
  CheckPositive("centring_time_constant_s", centring_time_constant_s, " s");
  dsp::CheckBelowNyquist(kWho, "highpass_hz", highpass_hz, sample_rate_hz);
  CheckOrder("highpass_order", highpass_order);
  dsp::CheckBelowNyquist(kWho, "lowpass_hz", lowpass_hz, sample_rate_hz);
  CheckOrder("lowpass_order", lowpass_order);
  if (!(lowpass_hz > highpass_hz)) {
    Reject("lowpass_hz = " + Number(lowpass_hz) +
           " Hz must be above highpass_hz = " + Number(highpass_hz) + " Hz");
  }
  if (notch_enabled) {
    dsp::CheckBelowNyquist(kWho, "notch_hz", notch_hz, sample_rate_hz);
    CheckPositive("notch_q", notch_q, "");
    if (!(notch_hz / notch_q < 0.5 * sample_rate_hz)) {
      Reject("notch_q = " + Number(notch_q) + " is too small: the notch would be " +
             Number(notch_hz / notch_q) + " Hz wide, more than the Nyquist frequency");
    }
    // One section each, after at most 4 + 4 of the band-pass.
    constexpr int kMaxHarmonics = 8;
    if (notch_harmonics < 1 || notch_harmonics > kMaxHarmonics) {
      Reject("notch_harmonics = " + std::to_string(notch_harmonics) + " must be in 1.." +
             std::to_string(kMaxHarmonics));
    }
    const double highest_hz = notch_hz * notch_harmonics;
    if (!(highest_hz < 0.5 * sample_rate_hz)) {
      Reject("notch_harmonics = " + std::to_string(notch_harmonics) + ": harmonic at " +
             Number(highest_hz) + " Hz is not below the Nyquist frequency " +
             Number(0.5 * sample_rate_hz) + " Hz");
    }
  }
  dsp::CheckBelowNyquist(kWho, "envelope_lowpass_hz", envelope_lowpass_hz, sample_rate_hz);
  CheckOrder("envelope_lowpass_order", envelope_lowpass_order);
  CheckPositive("envelope_rms_window_ms", envelope_rms_window_ms, " ms");
  const double window = std::round(envelope_rms_window_ms * 1e-3 * sample_rate_hz);
  if (window < 1.0 || window > static_cast<double>(dsp::MovingRms::kMaxWindowSamples)) {
    Reject("envelope_rms_window_ms = " + Number(envelope_rms_window_ms) + " ms is " +
           Number(window) + " samples at " + Number(sample_rate_hz) + " Hz; must be 1.." +
           std::to_string(dsp::MovingRms::kMaxWindowSamples));
  }
  if (!(std::isfinite(invalid_reset_ms) && invalid_reset_ms >= 0.0)) {
    Reject("invalid_reset_ms = " + Number(invalid_reset_ms) + " ms must be finite and >= 0");
  }
}

}  // namespace tentacle::emg
