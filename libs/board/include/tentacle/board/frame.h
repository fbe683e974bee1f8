// The acquisition board's framed stream on the host: an encoder (for the simulator and tests) and
// a streaming decoder that takes bytes as they arrive, hands out complete frames, resynchronises
// after garbage, truncated frames, bad checksums and impossible lengths, counts each and sequence
// gaps, and says which issue it saw. The layout and CRCs come from the one C header the firmware
// also compiles (firmware/acquisition_board/board_frame.h). Nothing here allocates.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "board_frame.h"

namespace tentacle::board {

constexpr std::uint8_t kSync0 = BOARD_FRAME_SYNC0;
constexpr std::uint8_t kSync1 = BOARD_FRAME_SYNC1;
constexpr std::uint8_t kVersion = BOARD_FRAME_VERSION;
constexpr std::size_t kHeaderSize = BOARD_FRAME_HEADER_SIZE;
constexpr std::size_t kCrcSize = BOARD_FRAME_CRC_SIZE;
constexpr int kMaxChannels = BOARD_FRAME_MAX_CHANNELS;
constexpr int kMaxSamplesPerChannel = BOARD_FRAME_MAX_SAMPLES_PER_CHANNEL;
constexpr int kMaxAdcBits = BOARD_FRAME_MAX_ADC_BITS;
constexpr std::size_t kMaxSamples = BOARD_FRAME_MAX_SAMPLES;
constexpr std::size_t kMaxFrameSize = BOARD_FRAME_MAX_SIZE;

constexpr std::uint8_t kFlagOverrun = BOARD_FRAME_FLAG_OVERRUN;
constexpr std::uint8_t kFlagClipped = BOARD_FRAME_FLAG_CLIPPED;
constexpr std::uint8_t kFlagSynthetic = BOARD_FRAME_FLAG_SYNTHETIC;
constexpr std::uint8_t kFlagReplayed = BOARD_FRAME_FLAG_REPLAYED;

/// CRC-8 of the header check (poly 0x07, init 0); Crc8("123456789") == 0xF4.
inline std::uint8_t Crc8(const std::uint8_t* data, std::size_t size) {
  return board_frame_crc8(data, size);
}
/// CRC-16/IBM-3740 of the frame (poly 0x1021, init 0xFFFF); Crc16("123456789") == 0x29B1.
inline std::uint16_t Crc16(const std::uint8_t* data, std::size_t size) {
  return board_frame_crc16(data, size);
}
/// Bytes on the wire of a frame with `channel_count` channels and `samples_per_channel` samples.
inline std::size_t FrameSize(int channel_count, int samples_per_channel) {
  return board_frame_size(static_cast<unsigned>(channel_count),
                          static_cast<unsigned>(samples_per_channel));
}

/// What a frame says about itself, apart from its samples.
struct FrameHeader {
  std::uint8_t flags = 0;
  std::uint32_t seq = 0;  ///< index of the frame's first sample since the board started
  int channel_count = 1;
  int samples_per_channel = 1;
  int adc_bits = 10;
};

/// What the decoder threw away or noticed, and why. Also bit positions of Frame::issues.
enum class DecodeIssue : std::uint8_t {
  kNone = 0,
  kGarbage,             ///< bytes that are not part of any frame (before a sync pattern)
  kBadHeader,           ///< a sync pattern whose header check (CRC-8) fails
  kUnsupportedVersion,  ///< a valid header of another protocol version
  kBadLength,           ///< channel count, samples per channel or ADC bits out of range
  kBadCrc,              ///< a complete frame whose CRC-16 does not match
  kTruncated,           ///< a frame cut short: the next frame's header starts inside it, or the
                        ///< line ended (Flush) with part of a frame buffered
  kOutOfRange,          ///< CRC fine, but a sample is not below 2^adc_bits (a sender bug)
  kSequenceGap,         ///< frames were lost: seq jumped forward
  kSequenceRestart,     ///< seq went backwards or the format changed: the board restarted
};
constexpr int kDecodeIssueCount = 10;
const char* DecodeIssueName(DecodeIssue issue);

/// One decoded frame. Samples are time-major: sample s of channel c is samples[s * C + c].
struct Frame {
  FrameHeader header;
  std::array<std::uint16_t, kMaxSamples> samples{};
  /// Samples per channel missing between the previous frame and this one (0 when contiguous).
  std::uint32_t samples_lost_before = 0;
  /// Bit (1 << DecodeIssue) for each issue the decoder saw since the previous frame.
  std::uint32_t issues_before = 0;

  std::size_t sample_count() const {
    return static_cast<std::size_t>(header.channel_count) *
           static_cast<std::size_t>(header.samples_per_channel);
  }
  std::uint16_t sample(int index, int channel) const {
    return samples[static_cast<std::size_t>(index * header.channel_count + channel)];
  }
  bool had_issue(DecodeIssue issue) const {
    return (issues_before & (1u << static_cast<unsigned>(issue))) != 0;
  }
};

/// A buffer holding one encoded frame.
struct FrameBuffer {
  std::array<std::uint8_t, kMaxFrameSize> bytes{};
  std::size_t size = 0;
  const std::uint8_t* data() const { return bytes.data(); }
};

/// Encodes `header` and `samples` (header.channel_count * header.samples_per_channel values,
/// time-major). Returns false, leaving out.size == 0, when a field is out of range or a sample
/// is not below 2^adc_bits.
bool EncodeFrame(const FrameHeader& header, const std::uint16_t* samples, FrameBuffer& out);

/// Counters of everything the decoder has seen since construction or Reset().
struct DecoderStats {
  std::uint64_t bytes_fed = 0;
  std::uint64_t bytes_in_frames = 0;  ///< bytes of the frames handed out
  std::uint64_t bytes_discarded = 0;  ///< every other byte: garbage and rejected frames
  std::uint64_t frames = 0;
  std::uint64_t garbage_bytes = 0;  ///< bytes skipped while looking for a sync pattern
  std::uint64_t bad_headers = 0;
  std::uint64_t unsupported_versions = 0;
  std::uint64_t bad_lengths = 0;
  std::uint64_t bad_crcs = 0;
  std::uint64_t truncated = 0;
  std::uint64_t out_of_range = 0;
  std::uint64_t sequence_gaps = 0;  ///< number of jumps forward
  std::uint64_t samples_lost = 0;   ///< per channel, summed over all gaps
  std::uint64_t frames_lost = 0;    ///< samples lost / samples per channel, rounded up
  std::uint64_t sequence_restarts = 0;

  /// Frames rejected for any reason (header, version, length, CRC, truncation, range).
  std::uint64_t rejected_frames() const {
    return bad_headers + unsupported_versions + bad_lengths + bad_crcs + truncated + out_of_range;
  }
};

/// Streaming decoder: feed bytes as they arrive, take complete frames out. A fixed buffer of a
/// few frames; no allocation. Invariant: bytes_fed == bytes_in_frames + bytes_discarded +
/// buffered().
class FrameDecoder {
 public:
  /// Appends received bytes; returns how many were taken. When the buffer is full the rest must
  /// be fed again after Next() has taken frames out (Next() always makes progress).
  std::size_t Feed(const std::uint8_t* data, std::size_t size);

  /// Extracts the next complete, valid frame into `frame`; false when none is buffered. Bytes
  /// that fail a check are dropped and counted, and decoding resumes at the next candidate sync
  /// pattern, so one bad byte costs at most the frame it hit.
  bool Next(Frame& frame);

  /// The line went quiet or closed, so the frame the decoder is waiting for will not complete:
  /// it is dropped as truncated (a lone leftover byte as garbage), and like Next() this returns
  /// any complete frame that was buffered behind it (after a false header, say). Call until it
  /// returns false; then buffered() == 0.
  bool Flush(Frame& frame);
  /// Forgets buffered bytes, statistics and the sequence (a new stream).
  void Reset();

  DecodeIssue last_issue() const { return last_issue_; }
  std::size_t buffered() const { return size_; }
  const DecoderStats& stats() const { return stats_; }

 private:
  static constexpr std::size_t kCapacity = 4 * kMaxFrameSize;

  const std::uint8_t* at(std::size_t offset) const { return buffer_.data() + start_ + offset; }
  void Discard(std::size_t count);
  void Note(DecodeIssue issue);
  /// Offset of the first position after `from` where a valid header starts inside the first
  /// `limit` buffered bytes; `limit` when none. `incomplete` tells whether a sync pattern was
  /// found whose header is not yet all buffered (its offset is returned then).
  std::size_t FindHeader(std::size_t from, std::size_t limit, bool& incomplete) const;

  std::array<std::uint8_t, kCapacity> buffer_{};
  std::size_t start_ = 0;  // first buffered byte
  std::size_t size_ = 0;   // buffered bytes from start_
  DecoderStats stats_;
  DecodeIssue last_issue_ = DecodeIssue::kNone;
  std::uint32_t pending_issues_ = 0;
  bool have_last_ = false;
  FrameHeader last_;
};

}  // namespace tentacle::board
