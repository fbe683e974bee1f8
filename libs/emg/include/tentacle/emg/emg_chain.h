// The EMG chain of the paper, per channel and sample by sample: centring, Butterworth high-pass
// and low-pass, mains notch(es), full-wave rectification and envelope. Every filter is designed
// at construction for the configured rate; Process() is causal, constant time and allocates
// nothing. MultiChannelEmgChain runs one chain per channel over interleaved frames.
#pragma once

#include <complex>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "tentacle/dsp/smoothers.h"
#include "tentacle/dsp/sos_cascade.h"
#include "tentacle/emg/emg_chain_config.h"

namespace tentacle::emg {

/// One output of the chain, in the unit of the raw input (e.g. ADC counts).
struct EmgSample {
  double filtered = 0.0;   ///< centred, band-passed and notched signal (bipolar)
  double rectified = 0.0;  ///< |filtered|
  double envelope = 0.0;   ///< smoothed activity level (>= 0 up to filter overshoot)
  /// false when the input was not finite (NaN, +-inf) or the state overflowed: filtered and
  /// rectified are 0, envelope holds its last valid value (0 after a reset).
  bool valid = true;
};

class EmgChain {
 public:
  /// Designs every filter for `config`; throws std::invalid_argument (see
  /// EmgChainConfig::Validate) when that is impossible. Allocates only for the RMS window.
  explicit EmgChain(const EmgChainConfig& config = {});

  /// Processes one raw sample. A non-finite sample is skipped (the state is held, the sample is
  /// reported invalid); after more than config.invalid_reset_ms of consecutive invalid samples
  /// the chain resets and starts again, as new, at the next finite sample. A state that
  /// overflows (inputs near 1e308) is detected on the output and also resets the chain.
  EmgSample Process(double raw) noexcept;

  /// Back to the state after construction.
  void Reset() noexcept;

  const EmgChainConfig& config() const { return config_; }
  /// The band-pass and notch sections, in processing order (without the centring).
  const dsp::SosCascade& filter() const { return filter_; }
  /// The low-pass envelope sections (designed even when the RMS envelope is used).
  const dsp::SosCascade& envelope_filter() const { return envelope_lowpass_; }
  /// The running mean the centring subtracts, input units.
  double centre() const { return centre_.value(); }
  /// Designed response from raw input to `filtered` at `frequency_hz`: centring times the
  /// cascade. The tests compare measured sinusoid gains against it.
  std::complex<double> FilterResponse(double frequency_hz) const;
  /// Invalid samples seen since construction (not cleared by Reset).
  std::uint64_t invalid_samples() const { return invalid_samples_; }
  /// Resets caused by long invalid runs or overflow since construction.
  std::uint64_t resets() const { return resets_; }

 private:
  EmgSample Invalid() noexcept;
  void ClearState() noexcept;

  // With an exactly constant input the IIR states decay into subnormal numbers (100+ cycles per
  // operation); they are zeroed once every kFlushPeriod samples when below kTinyState, which is
  // far below any physical signal in any unit.
  static constexpr std::uint32_t kFlushPeriod = 1024;
  static constexpr double kTinyState = 1e-150;

  EmgChainConfig config_;
  dsp::OnePoleLowPass centre_;
  dsp::SosCascade filter_;
  dsp::SosCascade envelope_lowpass_;
  dsp::MovingRms envelope_rms_;
  bool use_rms_;
  bool started_ = false;
  double last_envelope_ = 0.0;
  std::uint32_t invalid_run_ = 0;
  std::uint32_t invalid_reset_samples_;
  std::uint32_t flush_countdown_ = kFlushPeriod;
  std::uint64_t invalid_samples_ = 0;
  std::uint64_t resets_ = 0;
};

/// One EmgChain per channel, all with the same configuration.
class MultiChannelEmgChain {
 public:
  static constexpr std::size_t kMaxChannels = 16;

  /// Throws std::invalid_argument unless 1 <= channel_count <= kMaxChannels, or when the
  /// configuration is impossible.
  explicit MultiChannelEmgChain(std::size_t channel_count, const EmgChainConfig& config = {});

  /// One frame: `frame[c]` is the raw sample of channel c (channel_count() values); the result
  /// of channel c goes to `out[c]`. No allocation.
  void Process(const double* frame, EmgSample* out) noexcept;

  /// `frame_count` interleaved frames: samples[f * channel_count() + c]; results likewise.
  void ProcessBlock(const double* samples, std::size_t frame_count, EmgSample* out) noexcept;

  std::size_t channel_count() const { return chains_.size(); }
  EmgChain& channel(std::size_t c) { return chains_.at(c); }
  const EmgChain& channel(std::size_t c) const { return chains_.at(c); }
  void Reset() noexcept;

 private:
  std::vector<EmgChain> chains_;  // sized once in the constructor
};

}  // namespace tentacle::emg
