// A real EmgFrame (tentacle/emg/raw) serialized as the recorder receives it: the RTPS
// encapsulation header and the CDR body, made with the generated type and Fast CDR (189 bytes).
// Shared by the MCAP writer's and the recorder's benchmarks.
#pragma once

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include <cstdint>
#include <vector>

#include "emg.h"

namespace tentacle::mcap::bench {

inline std::vector<std::uint8_t> SerializedEmgFrame(std::uint64_t sequence) {
  tentacle::msg::EmgFrame frame;
  frame.header().source_id("tentacle-sensing");
  frame.header().sequence_number(sequence);
  frame.header().source_time_ns(1'700'000'000'000'000'000ll + static_cast<long long>(sequence));
  frame.header().origin_time_ns(frame.header().source_time_ns());
  frame.board_sequence(static_cast<std::uint32_t>(sequence));
  frame.sample_rate_hz(1000);
  frame.channel_count(8);
  frame.samples_per_channel(1);
  for (std::size_t i = 0; i < frame.samples_raw().size(); ++i) {
    frame.samples_raw()[i] =
        static_cast<std::uint16_t>(i < 8 ? 2048 + (sequence * 37 + i) % 300 : 0);
  }
  frame.adc_bits(12);
  std::vector<char> buffer(tentacle::msg::EmgFrame::getMaxCdrSerializedSize() + 4);
  eprosima::fastcdr::FastBuffer fast(buffer.data(), buffer.size());
  eprosima::fastcdr::Cdr cdr(fast, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN,
                             eprosima::fastcdr::Cdr::DDS_CDR);
  cdr.serialize_encapsulation();
  frame.serialize(cdr);
  return std::vector<std::uint8_t>(
      buffer.begin(), buffer.begin() + static_cast<long>(cdr.getSerializedDataLength()));
}

// A few distinct frames, so zstd sees the variation of real samples.
inline std::vector<std::vector<std::uint8_t>> Frames() {
  std::vector<std::vector<std::uint8_t>> frames;
  for (std::uint64_t s = 0; s < 64; ++s) frames.push_back(SerializedEmgFrame(s));
  return frames;
}

}  // namespace tentacle::mcap::bench
