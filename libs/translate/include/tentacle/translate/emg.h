// EmgFrame and EmgEnvelope <-> their plain structs: sensing writes both at 1 kHz (fixed arrays,
// nothing allocated), control reads the envelope and the offline tools the frames.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "emgPubSubTypes.h"

namespace tentacle::translate {

inline constexpr std::size_t kMaxEmgChannels = msg::kMaxEmgChannels;
inline constexpr std::size_t kMaxEmgFrameValues = msg::kMaxEmgFrameValues;

struct EmgFrame {
  std::uint32_t board_sequence = 0;  ///< the board's frame counter (wraps at 2^32)
  std::uint16_t sample_rate_hz = 0;
  std::size_t channel_count = 0;        ///< at most kMaxEmgChannels
  std::size_t samples_per_channel = 0;  ///< channel_count * samples_per_channel <= 64
  /// Interleaved by sample: samples_raw[s * channel_count + c], ADC counts.
  std::array<std::uint16_t, kMaxEmgFrameValues> samples_raw{};
  std::uint8_t adc_bits = 0;
};

struct EmgEnvelope {
  std::uint16_t sample_rate_hz = 0;
  std::size_t channel_count = 0;  ///< at most kMaxEmgChannels
  std::array<float, kMaxEmgChannels> filtered{};
  std::array<float, kMaxEmgChannels> envelope{};  ///< ADC counts, >= 0
  std::array<bool, kMaxEmgChannels> saturated{};
};

/// Fill every field of `out` but the header. Counts beyond the IDL bounds are cut to them (a
/// frame's samples to what fits in kMaxEmgFrameValues).
void ToMsg(const EmgFrame& frame, msg::EmgFrame& out);
void ToMsg(const EmgEnvelope& envelope, msg::EmgEnvelope& out);
/// A malformed sample's counts are cut to the IDL bounds in the same way.
EmgFrame FromMsg(const msg::EmgFrame& frame);
EmgEnvelope FromMsg(const msg::EmgEnvelope& envelope);

}  // namespace tentacle::translate
