// Encoder and streaming decoder of the acquisition board's frames.
#include "tentacle/board/frame.h"

#include <algorithm>
#include <cstring>

namespace tentacle::board {

const char* DecodeIssueName(DecodeIssue issue) {
  switch (issue) {
    case DecodeIssue::kNone:
      return "none";
    case DecodeIssue::kGarbage:
      return "garbage between frames";
    case DecodeIssue::kBadHeader:
      return "bad header check";
    case DecodeIssue::kUnsupportedVersion:
      return "unsupported protocol version";
    case DecodeIssue::kBadLength:
      return "impossible channel count, samples per channel or ADC bits";
    case DecodeIssue::kBadCrc:
      return "bad CRC";
    case DecodeIssue::kTruncated:
      return "truncated frame";
    case DecodeIssue::kOutOfRange:
      return "sample beyond the ADC range";
    case DecodeIssue::kSequenceGap:
      return "sequence gap (frames lost)";
    case DecodeIssue::kSequenceRestart:
      return "sequence restart (board restarted)";
  }
  return "unknown";
}

bool EncodeFrame(const FrameHeader& header, const std::uint16_t* samples, FrameBuffer& out) {
  out.size = 0;
  // Range-check before narrowing: a negative int must not wrap into a valid byte.
  if (header.channel_count < 1 || header.channel_count > kMaxChannels ||
      header.samples_per_channel < 1 || header.samples_per_channel > kMaxSamplesPerChannel ||
      header.adc_bits < 1 || header.adc_bits > kMaxAdcBits) {
    return false;
  }
  out.size = board_frame_encode(out.bytes.data(), out.bytes.size(), header.flags, header.seq,
                                static_cast<std::uint8_t>(header.channel_count),
                                static_cast<std::uint8_t>(header.samples_per_channel),
                                static_cast<std::uint8_t>(header.adc_bits), samples);
  return out.size != 0;
}

std::size_t FrameDecoder::Feed(const std::uint8_t* data, std::size_t size) {
  if (start_ + size_ + size > kCapacity && start_ > 0) {
    // Compact only when the tail is out of room: at most once per buffer's worth of input.
    std::memmove(buffer_.data(), buffer_.data() + start_, size_);
    start_ = 0;
  }
  const std::size_t take = std::min(size, kCapacity - start_ - size_);
  if (take > 0) std::memcpy(buffer_.data() + start_ + size_, data, take);
  size_ += take;
  stats_.bytes_fed += take;
  return take;
}

void FrameDecoder::Discard(std::size_t count) {
  start_ += count;
  size_ -= count;
  stats_.bytes_discarded += count;
  if (size_ == 0) start_ = 0;
}

void FrameDecoder::Note(DecodeIssue issue) {
  last_issue_ = issue;
  pending_issues_ |= 1u << static_cast<unsigned>(issue);
}

std::size_t FrameDecoder::FindHeader(std::size_t from, std::size_t limit, bool& incomplete) const {
  incomplete = false;
  for (std::size_t q = from; q < limit; ++q) {
    if (at(q)[0] != kSync0) continue;
    if (q + kHeaderSize > size_) {
      // Maybe a header, maybe not: keep it and decide when the rest has arrived.
      incomplete = true;
      return q;
    }
    if (board_frame_check_header(at(q)) == BOARD_FRAME_OK) return q;
  }
  return limit;
}

bool FrameDecoder::Next(Frame& frame) {
  while (size_ > 0) {
    // Hunt for the sync pattern; a lone 0xA5 at the end may be the start of one.
    std::size_t skip = 0;
    while (skip < size_ &&
           !(at(skip)[0] == kSync0 && (skip + 1 == size_ || at(skip)[1] == kSync1))) {
      ++skip;
    }
    if (skip > 0) {
      stats_.garbage_bytes += skip;
      Note(DecodeIssue::kGarbage);
      Discard(skip);
      continue;
    }
    if (size_ < kHeaderSize) return false;

    // A false sync inside sample data fails here with probability 255/256 (and then the field
    // checks), so the decoder rarely waits for a frame that is not there. Each rejection drops
    // one byte only: a real frame may start right after the false sync.
    switch (board_frame_check_header(at(0))) {
      case BOARD_FRAME_OK:
        break;
      case BOARD_FRAME_ERR_VERSION:
        ++stats_.unsupported_versions;
        Note(DecodeIssue::kUnsupportedVersion);
        Discard(1);
        continue;
      case BOARD_FRAME_ERR_LENGTH:
        ++stats_.bad_lengths;
        Note(DecodeIssue::kBadLength);
        Discard(1);
        continue;
      default:
        ++stats_.bad_headers;
        Note(DecodeIssue::kBadHeader);
        Discard(1);
        continue;
    }
    const std::size_t frame_size = board_frame_size_of(at(0));
    if (size_ < frame_size) return false;

    const int body = board_frame_check_body(at(0));
    if (body == BOARD_FRAME_ERR_CRC) {
      // If a valid header starts inside the span, this frame was cut short by the next one:
      // resume there. Otherwise no frame starts inside it, and the whole span goes.
      bool incomplete = false;
      const std::size_t next = FindHeader(1, frame_size, incomplete);
      if (next < frame_size && !incomplete) {
        ++stats_.truncated;
        Note(DecodeIssue::kTruncated);
      } else {
        ++stats_.bad_crcs;
        Note(DecodeIssue::kBadCrc);
      }
      Discard(next);
      continue;
    }
    if (body == BOARD_FRAME_ERR_RANGE) {
      ++stats_.out_of_range;
      Note(DecodeIssue::kOutOfRange);
      Discard(frame_size);
      continue;
    }

    const std::uint8_t* bytes = at(0);
    FrameHeader& header = frame.header;
    header.flags = bytes[3];
    header.seq = board_frame_get_u32(bytes + 4);
    header.channel_count = bytes[8];
    header.samples_per_channel = bytes[9];
    header.adc_bits = bytes[10];
    const std::size_t count = frame.sample_count();
    for (std::size_t i = 0; i < count; ++i) {
      frame.samples[i] = board_frame_get_u16(bytes + kHeaderSize + 2 * i);
    }
    frame.samples_lost_before = 0;
    if (have_last_) {
      const std::uint32_t expected =
          last_.seq + static_cast<std::uint32_t>(last_.samples_per_channel);
      const std::uint32_t ahead = header.seq - expected;  // modulo 2^32: wraps after 49 days
      const bool format_changed =
          header.channel_count != last_.channel_count || header.adc_bits != last_.adc_bits;
      if (format_changed || ahead >= 0x80000000u) {
        ++stats_.sequence_restarts;
        Note(DecodeIssue::kSequenceRestart);
      } else if (ahead != 0) {
        ++stats_.sequence_gaps;
        stats_.samples_lost += ahead;
        const auto per_frame = static_cast<std::uint32_t>(header.samples_per_channel);
        stats_.frames_lost += (ahead + per_frame - 1) / per_frame;
        frame.samples_lost_before = ahead;
        Note(DecodeIssue::kSequenceGap);
      }
    }
    frame.issues_before = pending_issues_;
    pending_issues_ = 0;
    last_ = header;
    have_last_ = true;
    ++stats_.frames;
    stats_.bytes_in_frames += frame_size;
    start_ += frame_size;
    size_ -= frame_size;
    if (size_ == 0) start_ = 0;
    return true;
  }
  return false;
}

bool FrameDecoder::Flush(Frame& frame) {
  while (size_ > 0) {
    if (Next(frame)) return true;
    if (size_ == 0) break;
    // Next() stopped at an incomplete candidate: drop it up to the next possible header.
    const bool sync_pair = size_ >= 2 && at(0)[1] == kSync1;
    bool incomplete = false;
    const std::size_t next = FindHeader(1, size_, incomplete);
    if (sync_pair) {
      ++stats_.truncated;
      Note(DecodeIssue::kTruncated);
    } else {
      stats_.garbage_bytes += next;
      Note(DecodeIssue::kGarbage);
    }
    Discard(next);
  }
  return false;
}

void FrameDecoder::Reset() {
  start_ = 0;
  size_ = 0;
  stats_ = DecoderStats();
  last_issue_ = DecodeIssue::kNone;
  pending_issues_ = 0;
  have_last_ = false;
  last_ = FrameHeader();
}

}  // namespace tentacle::board
