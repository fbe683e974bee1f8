// Properties of FrameDecoder that hold for every byte sequence.
#include "tentacle/board/frame_fuzz.h"

#include <algorithm>
#include <cstring>

#include "tentacle/board/frame.h"

namespace tentacle::board {

namespace {

struct PassResult {
  std::uint64_t frames = 0;
  std::uint64_t hash = 14695981039346656037ull;  // FNV-1a over every frame's content
  std::string error;
};

void Mix(std::uint64_t& hash, std::uint64_t value) {
  for (int i = 0; i < 8; ++i) {
    hash ^= (value >> (8 * i)) & 0xFF;
    hash *= 1099511628211ull;
  }
}

void MixFrame(std::uint64_t& hash, const Frame& frame) {
  Mix(hash, frame.header.seq);
  Mix(hash, frame.header.flags);
  Mix(hash, static_cast<std::uint64_t>(frame.header.channel_count));
  Mix(hash, static_cast<std::uint64_t>(frame.header.samples_per_channel));
  Mix(hash, static_cast<std::uint64_t>(frame.header.adc_bits));
  Mix(hash, frame.samples_lost_before);
  for (std::size_t i = 0; i < frame.sample_count(); ++i) Mix(hash, frame.samples[i]);
}

bool Balanced(const FrameDecoder& decoder) {
  const DecoderStats& s = decoder.stats();
  return s.bytes_fed == s.bytes_in_frames + s.bytes_discarded + decoder.buffered();
}

std::string CheckFrame(const Frame& frame, const std::uint8_t* input, std::size_t size) {
  const FrameHeader& h = frame.header;
  FrameBuffer encoded;
  if (!EncodeFrame(h, frame.samples.data(), encoded)) return "a frame that cannot be re-encoded";
  if (board_frame_check_header(encoded.data()) != BOARD_FRAME_OK ||
      board_frame_check_body(encoded.data()) != BOARD_FRAME_OK) {
    return "a frame that fails its own checks";
  }
  // The decoder must never make a frame up: its bytes are somewhere in the input.
  const std::uint8_t* end = input + size;
  const auto found = std::search(input, end, encoded.data(), encoded.data() + encoded.size);
  if (found == end) return "a frame that is not in the input";
  return {};
}

PassResult Decode(const std::uint8_t* input, std::size_t size, std::uint8_t chunk_seed,
                  bool whole) {
  PassResult result;
  FrameDecoder decoder;
  Frame frame;
  std::uint32_t lcg = chunk_seed * 2654435761u + 1u;
  std::size_t offset = 0;
  while (offset < size) {
    std::size_t chunk = size - offset;
    if (!whole) {
      lcg = lcg * 1664525u + 1013904223u;
      chunk = std::min<std::size_t>(chunk, 1 + (lcg >> 24) % 64);
    }
    const std::size_t end = offset + chunk;
    while (offset < end) {
      const std::size_t taken = decoder.Feed(input + offset, end - offset);
      offset += taken;
      bool got = false;
      while (decoder.Next(frame)) {
        got = true;
        ++result.frames;
        std::string error = CheckFrame(frame, input, size);
        if (!error.empty()) {
          result.error = error;
          return result;
        }
        MixFrame(result.hash, frame);
      }
      if (!Balanced(decoder)) {
        result.error = "bytes fed != bytes in frames + discarded + buffered";
        return result;
      }
      if (taken == 0 && !got) {
        result.error = "Feed took nothing and Next gave nothing: the decoder is stuck";
        return result;
      }
    }
  }
  while (decoder.Flush(frame)) {
    ++result.frames;
    std::string error = CheckFrame(frame, input, size);
    if (!error.empty()) {
      result.error = "after Flush: " + error;
      return result;
    }
    MixFrame(result.hash, frame);
  }
  if (decoder.buffered() != 0) result.error = "Flush left bytes buffered";
  if (!Balanced(decoder)) result.error = "the accounting does not balance after Flush";
  if (decoder.stats().frames != result.frames) result.error = "stats().frames is wrong";
  return result;
}

}  // namespace

std::string CheckFrameDecoder(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return {};
  const PassResult chunked = Decode(data + 1, size - 1, data[0], false);
  if (!chunked.error.empty()) return "chunked: " + chunked.error;
  const PassResult whole = Decode(data + 1, size - 1, data[0], true);
  if (!whole.error.empty()) return "whole: " + whole.error;
  if (chunked.frames != whole.frames || chunked.hash != whole.hash) {
    return "the frames depend on how the input was split: " + std::to_string(chunked.frames) +
           " frames chunked, " + std::to_string(whole.frames) + " whole";
  }
  return {};
}

}  // namespace tentacle::board
