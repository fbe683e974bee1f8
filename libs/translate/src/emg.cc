// EMG translators (emg.h).
#include "tentacle/translate/emg.h"

#include <algorithm>

namespace tentacle::translate {
namespace {

std::size_t Channels(std::size_t count) { return std::min(count, kMaxEmgChannels); }

// Samples per channel that fit in the frame's values with `channels` channels.
std::size_t SamplesPerChannel(std::size_t samples, std::size_t channels) {
  return channels == 0 ? 0 : std::min(samples, kMaxEmgFrameValues / channels);
}

}  // namespace

void ToMsg(const EmgFrame& f, msg::EmgFrame& out) {
  const std::size_t channels = Channels(f.channel_count);
  out.board_sequence(f.board_sequence);
  out.sample_rate_hz(f.sample_rate_hz);
  out.channel_count(static_cast<std::uint8_t>(channels));
  out.samples_per_channel(
      static_cast<std::uint8_t>(SamplesPerChannel(f.samples_per_channel, channels)));
  out.samples_raw() = f.samples_raw;
  out.adc_bits(f.adc_bits);
}

void ToMsg(const EmgEnvelope& e, msg::EmgEnvelope& out) {
  const std::size_t channels = Channels(e.channel_count);
  out.sample_rate_hz(e.sample_rate_hz);
  out.channel_count(static_cast<std::uint8_t>(channels));
  out.filtered() = e.filtered;
  out.envelope() = e.envelope;
  out.saturated() = e.saturated;
}

EmgFrame FromMsg(const msg::EmgFrame& f) {
  EmgFrame out;
  out.board_sequence = f.board_sequence();
  out.sample_rate_hz = f.sample_rate_hz();
  out.channel_count = Channels(f.channel_count());
  out.samples_per_channel = SamplesPerChannel(f.samples_per_channel(), out.channel_count);
  out.samples_raw = f.samples_raw();
  out.adc_bits = f.adc_bits();
  return out;
}

EmgEnvelope FromMsg(const msg::EmgEnvelope& e) {
  EmgEnvelope out;
  out.sample_rate_hz = e.sample_rate_hz();
  out.channel_count = Channels(e.channel_count());
  out.filtered = e.filtered();
  out.envelope = e.envelope();
  out.saturated = e.saturated();
  return out;
}

}  // namespace tentacle::translate
