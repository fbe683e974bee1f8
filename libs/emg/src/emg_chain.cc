// The per-channel EMG chain and its multi-channel wrapper.
#include "tentacle/emg/emg_chain.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "tentacle/dsp/filter_design.h"

namespace tentacle::emg {

namespace {

const EmgChainConfig& Validated(const EmgChainConfig& config) {
  config.Validate();
  return config;
}

dsp::SosCascade DesignFilter(const EmgChainConfig& config) {
  const double fs = config.sample_rate_hz;
  dsp::SosCascade cascade =
      dsp::DesignButterworthHighPass(config.highpass_order, config.highpass_hz, fs);
  cascade.Append(dsp::DesignButterworthLowPass(config.lowpass_order, config.lowpass_hz, fs));
  if (config.notch_enabled) {
    for (int h = 1; h <= config.notch_harmonics; ++h) {
      cascade.Append(dsp::DesignNotch(config.notch_hz * h, config.notch_q, fs));
    }
  }
  return cascade;
}

}  // namespace

EmgChain::EmgChain(const EmgChainConfig& config)
    : config_(Validated(config)),
      centre_(config.centring_time_constant_s, config.sample_rate_hz),
      filter_(DesignFilter(config)),
      envelope_lowpass_(dsp::DesignButterworthLowPass(
          config.envelope_lowpass_order, config.envelope_lowpass_hz, config.sample_rate_hz)),
      // The ring is only as long as needed: one sample when the low-pass envelope is used.
      envelope_rms_(config.envelope == EnvelopeKind::kMovingRms
                        ? static_cast<std::size_t>(config.RmsWindowSamples())
                        : 1),
      use_rms_(config.envelope == EnvelopeKind::kMovingRms),
      invalid_reset_samples_(static_cast<std::uint32_t>(config.InvalidResetSamples())) {}

EmgSample EmgChain::Process(double raw) noexcept {
  if (!std::isfinite(raw)) return Invalid();
  invalid_run_ = 0;
  if (!started_) {
    centre_.Reset(raw);
    started_ = true;
  }
  // The mean before this sample, so a step in the input shows fully in the first output.
  const double centred = raw - centre_.value();
  centre_.Process(raw);
  EmgSample out;
  out.filtered = filter_.Process(centred);
  out.rectified = std::fabs(out.filtered);
  out.envelope =
      use_rms_ ? envelope_rms_.Process(out.filtered) : envelope_lowpass_.Process(out.rectified);
  if (!std::isfinite(out.envelope) || !std::isfinite(out.filtered)) {
    // A finite input near the top of the double range overflowed a state: start again rather
    // than carry inf or NaN forever.
    ClearState();
    ++resets_;
    ++invalid_samples_;
    return EmgSample{0.0, 0.0, 0.0, false};
  }
  if (--flush_countdown_ == 0) {
    flush_countdown_ = kFlushPeriod;
    filter_.FlushTinyState(kTinyState);
    envelope_lowpass_.FlushTinyState(kTinyState);
    if (std::fabs(centre_.value()) < kTinyState) centre_.Reset(0.0);
  }
  last_envelope_ = out.envelope;
  return out;
}

EmgSample EmgChain::Invalid() noexcept {
  ++invalid_samples_;
  if (invalid_run_ < invalid_reset_samples_) {
    ++invalid_run_;
  } else if (started_) {
    ClearState();
    ++resets_;
  }
  return EmgSample{0.0, 0.0, last_envelope_, false};
}

void EmgChain::ClearState() noexcept {
  filter_.Reset();
  envelope_lowpass_.Reset();
  envelope_rms_.Reset();
  started_ = false;
  last_envelope_ = 0.0;
  flush_countdown_ = kFlushPeriod;
}

void EmgChain::Reset() noexcept {
  ClearState();
  invalid_run_ = 0;
}

std::complex<double> EmgChain::FilterResponse(double frequency_hz) const {
  // Centring: y[n] = x[n] - m[n-1], m[n] = m[n-1] + a (x[n] - m[n-1]), so
  // Y / X = (1 - z^-1) / (1 - (1 - a) z^-1).
  const double fs = config_.sample_rate_hz;
  const double a = centre_.alpha();
  const std::complex<double> z1 = std::polar(1.0, -2.0 * M_PI * frequency_hz / fs);
  const std::complex<double> centring = (1.0 - z1) / (1.0 - (1.0 - a) * z1);
  return centring * dsp::FrequencyResponse(filter_, frequency_hz, fs);
}

namespace {

std::size_t CheckedChannels(std::size_t channel_count) {
  if (channel_count < 1 || channel_count > MultiChannelEmgChain::kMaxChannels) {
    throw std::invalid_argument(
        "MultiChannelEmgChain: channel_count = " + std::to_string(channel_count) +
        " must be in 1.." + std::to_string(MultiChannelEmgChain::kMaxChannels));
  }
  return channel_count;
}

}  // namespace

MultiChannelEmgChain::MultiChannelEmgChain(std::size_t channel_count,
                                           const EmgChainConfig& config) {
  chains_.reserve(CheckedChannels(channel_count));
  for (std::size_t c = 0; c < channel_count; ++c) chains_.emplace_back(config);
}

void MultiChannelEmgChain::Process(const double* frame, EmgSample* out) noexcept {
  const std::size_t channels = chains_.size();
  for (std::size_t c = 0; c < channels; ++c) out[c] = chains_[c].Process(frame[c]);
}

void MultiChannelEmgChain::ProcessBlock(const double* samples, std::size_t frame_count,
                                        EmgSample* out) noexcept {
  const std::size_t channels = chains_.size();
  for (std::size_t f = 0; f < frame_count; ++f) {
    Process(samples + f * channels, out + f * channels);
  }
}

void MultiChannelEmgChain::Reset() noexcept {
  for (auto& chain : chains_) chain.Reset();
}

}  // namespace tentacle::emg
