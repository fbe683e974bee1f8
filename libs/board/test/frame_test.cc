// The frame codec: CRC check values, the worked examples of docs/acquisition-board.md byte for
// byte, encoder limits, and the decoder's resynchronisation after every kind of damage.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "tentacle/board/frame.h"
#include "tentacle/board/random.h"

namespace tentacle::board {
namespace {

using Bytes = std::vector<std::uint8_t>;

Bytes Encode(const FrameHeader& header, const std::vector<std::uint16_t>& samples) {
  FrameBuffer buffer;
  EXPECT_TRUE(EncodeFrame(header, samples.data(), buffer));
  return Bytes(buffer.bytes.begin(), buffer.bytes.begin() + static_cast<long>(buffer.size));
}

FrameHeader Header(std::uint32_t seq, int channels = 1, int per_channel = 1, int bits = 10) {
  FrameHeader header;
  header.seq = seq;
  header.channel_count = channels;
  header.samples_per_channel = per_channel;
  header.adc_bits = bits;
  return header;
}

// A frame whose checks all pass except what `patch` breaks afterwards; CRCs recomputed when
// `fix_crcs` so that only the field itself is wrong.
Bytes Patched(const Bytes& frame, std::size_t index, std::uint8_t value, bool fix_crcs) {
  Bytes out = frame;
  out[index] = value;
  if (fix_crcs) {
    out[11] = Crc8(out.data(), 11);
    board_frame_put_u16(out.data() + out.size() - 2, Crc16(out.data(), out.size() - 2));
  }
  return out;
}

struct Decoded {
  std::vector<Frame> frames;
  DecoderStats stats;
};

Decoded DecodeAll(const Bytes& stream, std::size_t chunk = 7, bool flush = true) {
  FrameDecoder decoder;
  Decoded out;
  Frame frame;
  std::size_t offset = 0;
  while (offset < stream.size()) {
    const std::size_t n = std::min(chunk, stream.size() - offset);
    std::size_t fed = 0;
    while (fed < n) {
      fed += decoder.Feed(stream.data() + offset + fed, n - fed);
      while (decoder.Next(frame)) out.frames.push_back(frame);
    }
    offset += n;
  }
  if (flush) {
    while (decoder.Flush(frame)) out.frames.push_back(frame);
    EXPECT_EQ(decoder.buffered(), 0u);
  }
  out.stats = decoder.stats();
  EXPECT_EQ(out.stats.bytes_fed,
            out.stats.bytes_in_frames + out.stats.bytes_discarded + decoder.buffered());
  return out;
}

void Append(Bytes& to, const Bytes& from) { to.insert(to.end(), from.begin(), from.end()); }

// Bit-serial CRC-16/IBM-3740, the textbook shift register, to check the byte-wise formula.
std::uint16_t ReferenceCrc16(const std::uint8_t* data, std::size_t size) {
  std::uint16_t crc = 0xFFFF;
  for (std::size_t i = 0; i < size; ++i) {
    crc = static_cast<std::uint16_t>(crc ^ (data[i] << 8));
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x8000) ? static_cast<std::uint16_t>((crc << 1) ^ 0x1021)
                           : static_cast<std::uint16_t>(crc << 1);
    }
  }
  return crc;
}

TEST(BoardCrc, CheckValues) {
  const char* check = "123456789";
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(check);
  EXPECT_EQ(Crc8(bytes, 9), 0xF4);
  EXPECT_EQ(Crc16(bytes, 9), 0x29B1);
  EXPECT_EQ(ReferenceCrc16(bytes, 9), 0x29B1);
}

TEST(BoardCrc, ByteWiseFormulaMatchesTheShiftRegister) {
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    Bytes data(1 + rng.NextU64() % 600);
    for (auto& b : data) b = static_cast<std::uint8_t>(rng.NextU64());
    ASSERT_EQ(Crc16(data.data(), data.size()), ReferenceCrc16(data.data(), data.size()));
  }
}

TEST(BoardFrame, WorkedExampleOneChannel) {
  // docs/acquisition-board.md, example 1: synthetic, seq 1000, one 10-bit sample of 512.
  FrameHeader header = Header(1000);
  header.flags = kFlagSynthetic;
  const Bytes expected = {0xA5, 0x5A, 0x01, 0x04, 0xE8, 0x03, 0x00, 0x00,
                          0x01, 0x01, 0x0A, 0xE8, 0x00, 0x02, 0x71, 0x1C};
  EXPECT_EQ(Encode(header, {512}), expected);
  EXPECT_EQ(FrameSize(1, 1), 16u);
}

TEST(BoardFrame, WorkedExampleTwoChannels) {
  // Example 2: two 12-bit channels at mid-scale and full scale, seq 0x12345678.
  FrameHeader header = Header(0x12345678u, 2, 1, 12);
  header.flags = kFlagSynthetic;
  const Bytes expected = {0xA5, 0x5A, 0x01, 0x04, 0x78, 0x56, 0x34, 0x12, 0x02,
                          0x01, 0x0C, 0xE9, 0x00, 0x08, 0xFF, 0x0F, 0x9C, 0x62};
  const Bytes encoded = Encode(header, {2048, 4095});
  EXPECT_EQ(encoded, expected);
  const Decoded decoded = DecodeAll(encoded);
  ASSERT_EQ(decoded.frames.size(), 1u);
  const Frame& frame = decoded.frames[0];
  EXPECT_EQ(frame.header.seq, 0x12345678u);
  EXPECT_EQ(frame.header.flags, kFlagSynthetic);
  EXPECT_EQ(frame.header.channel_count, 2);
  EXPECT_EQ(frame.header.adc_bits, 12);
  EXPECT_EQ(frame.sample(0, 0), 2048);
  EXPECT_EQ(frame.sample(0, 1), 4095);
  EXPECT_EQ(frame.issues_before, 0u);
}

TEST(BoardFrame, SizesAndLimits) {
  EXPECT_EQ(FrameSize(16, 1), 46u);
  EXPECT_EQ(FrameSize(16, 16), kMaxFrameSize);
  EXPECT_EQ(kMaxFrameSize, 526u);
  FrameBuffer out;
  std::vector<std::uint16_t> samples(kMaxSamples, 0);
  EXPECT_TRUE(EncodeFrame(Header(0, 16, 16, 16), samples.data(), out));
  EXPECT_EQ(out.size, kMaxFrameSize);
  for (const FrameHeader& bad : {Header(0, 0), Header(0, 17), Header(0, -1), Header(0, 1, 0),
                                 Header(0, 1, 17), Header(0, 1, 1, 0), Header(0, 1, 1, 17)}) {
    EXPECT_FALSE(EncodeFrame(bad, samples.data(), out));
    EXPECT_EQ(out.size, 0u);
  }
  const std::uint16_t too_big = 1024;
  EXPECT_FALSE(EncodeFrame(Header(0, 1, 1, 10), &too_big, out));
  const std::uint16_t largest = 1023;
  EXPECT_TRUE(EncodeFrame(Header(0, 1, 1, 10), &largest, out));
}

TEST(BoardDecoder, CleanStreamInAnyChunking) {
  Bytes stream;
  for (std::uint32_t seq = 0; seq < 300; ++seq) {
    Append(stream,
           Encode(Header(seq, 3, 1, 12), {static_cast<std::uint16_t>(seq),
                                          static_cast<std::uint16_t>(seq * 3 % 4096), 4095}));
  }
  for (std::size_t chunk : {1u, 2u, 15u, 16u, 17u, 64u, 5000u}) {
    const Decoded d = DecodeAll(stream, chunk);
    ASSERT_EQ(d.frames.size(), 300u) << "chunk " << chunk;
    for (std::uint32_t i = 0; i < 300; ++i) {
      EXPECT_EQ(d.frames[i].header.seq, i);
      EXPECT_EQ(d.frames[i].sample(0, 0), i);
      EXPECT_EQ(d.frames[i].sample(0, 1), i * 3 % 4096);
      EXPECT_EQ(d.frames[i].issues_before, 0u);
    }
    EXPECT_EQ(d.stats.bytes_discarded, 0u);
    EXPECT_EQ(d.stats.rejected_frames(), 0u);
    EXPECT_EQ(d.stats.sequence_gaps, 0u);
  }
}

TEST(BoardDecoder, GarbageBeforeAFrameIsCountedAndSkipped) {
  Bytes stream = {0x00, 0xFF, 0x5A, 0xA5, 0x00, 0x13};  // 0xA5 without 0x5A after it
  Append(stream, Encode(Header(5), {100}));
  const Decoded d = DecodeAll(stream);
  ASSERT_EQ(d.frames.size(), 1u);
  EXPECT_EQ(d.frames[0].sample(0, 0), 100);
  EXPECT_EQ(d.stats.garbage_bytes, 6u);
  EXPECT_TRUE(d.frames[0].had_issue(DecodeIssue::kGarbage));
  EXPECT_FALSE(d.frames[0].had_issue(DecodeIssue::kBadCrc));
}

TEST(BoardDecoder, FalseSyncInGarbageIsABadHeader) {
  Bytes stream = {0xA5, 0x5A, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00, 0x01, 0x01, 0x0A, 0x00};
  Append(stream, Encode(Header(0), {1}));
  const Decoded d = DecodeAll(stream);
  ASSERT_EQ(d.frames.size(), 1u);
  EXPECT_EQ(d.stats.bad_headers, 1u);
  EXPECT_TRUE(d.frames[0].had_issue(DecodeIssue::kBadHeader));
}

TEST(BoardDecoder, BadCrcDropsOnlyThatFrameAndTheGapIsCounted) {
  Bytes stream;
  Append(stream, Encode(Header(0), {10}));
  Bytes damaged = Encode(Header(1), {11});
  damaged[12] ^= 0x01;  // one bit of the sample
  Append(stream, damaged);
  Append(stream, Encode(Header(2), {12}));
  const Decoded d = DecodeAll(stream);
  ASSERT_EQ(d.frames.size(), 2u);
  EXPECT_EQ(d.stats.bad_crcs, 1u);
  EXPECT_EQ(d.stats.garbage_bytes, 0u);  // the whole span went as one rejected frame
  EXPECT_EQ(d.stats.bytes_discarded, 16u);
  EXPECT_EQ(d.stats.sequence_gaps, 1u);
  EXPECT_EQ(d.stats.frames_lost, 1u);
  EXPECT_EQ(d.frames[1].header.seq, 2u);
  EXPECT_EQ(d.frames[1].samples_lost_before, 1u);
  EXPECT_TRUE(d.frames[1].had_issue(DecodeIssue::kBadCrc));
  EXPECT_TRUE(d.frames[1].had_issue(DecodeIssue::kSequenceGap));
}

TEST(BoardDecoder, TruncatedFrameIsRecognisedWhenTheNextHeaderStartsInside) {
  Bytes stream;
  Append(stream, Encode(Header(0, 4), {1, 2, 3, 4}));
  const Bytes cut = Encode(Header(1, 4), {5, 6, 7, 8});
  stream.insert(stream.end(), cut.begin(), cut.begin() + 15);  // 24-byte frame, 15 sent
  Append(stream, Encode(Header(2, 4), {9, 10, 11, 12}));
  const Decoded d = DecodeAll(stream);
  ASSERT_EQ(d.frames.size(), 2u);
  EXPECT_EQ(d.frames[1].sample(0, 3), 12);
  EXPECT_EQ(d.stats.truncated, 1u);
  EXPECT_EQ(d.stats.bad_crcs, 0u);
  EXPECT_EQ(d.stats.bytes_discarded, 15u);
  EXPECT_TRUE(d.frames[1].had_issue(DecodeIssue::kTruncated));
}

TEST(BoardDecoder, AFalseHeaderThatPassesItsChecksDoesNotSwallowTheNextFrame) {
  // Garbage that happens to form a valid 16-channel header: the decoder waits for 46 bytes,
  // the CRC-16 fails, and the real frame that started inside the span is decoded.
  Bytes stream = Encode(Header(0, 16), std::vector<std::uint16_t>(16, 0));
  stream.resize(kHeaderSize);
  const Bytes real = Encode(Header(1), {42});
  Append(stream, real);
  Append(stream, Encode(Header(2), {43}));
  for (std::size_t chunk : {1u, 5u, 100u}) {
    const Decoded d = DecodeAll(stream, chunk);
    ASSERT_EQ(d.frames.size(), 2u) << "chunk " << chunk;
    EXPECT_EQ(d.frames[0].sample(0, 0), 42);
    EXPECT_EQ(d.frames[1].sample(0, 0), 43);
    EXPECT_EQ(d.stats.rejected_frames(), 1u);
    EXPECT_EQ(d.stats.bytes_discarded, kHeaderSize);
  }
}

TEST(BoardDecoder, FlushCountsAPartialFrameAsTruncated) {
  Bytes stream = Encode(Header(0), {1});
  const Bytes second = Encode(Header(1), {2});
  stream.insert(stream.end(), second.begin(), second.begin() + 9);
  FrameDecoder decoder;
  decoder.Feed(stream.data(), stream.size());
  Frame frame;
  EXPECT_TRUE(decoder.Next(frame));
  EXPECT_FALSE(decoder.Next(frame));
  EXPECT_EQ(decoder.buffered(), 9u);
  EXPECT_FALSE(decoder.Flush(frame));
  EXPECT_EQ(decoder.buffered(), 0u);
  EXPECT_EQ(decoder.stats().truncated, 1u);
  EXPECT_EQ(decoder.last_issue(), DecodeIssue::kTruncated);
}

TEST(BoardDecoder, ImpossibleFieldsWithAValidHeaderCheck) {
  const Bytes good = Encode(Header(0, 1), {7});
  struct Case {
    std::size_t index;
    std::uint8_t value;
    DecodeIssue issue;
  };
  for (const Case& c : {Case{8, 0, DecodeIssue::kBadLength}, Case{8, 17, DecodeIssue::kBadLength},
                        Case{9, 0, DecodeIssue::kBadLength}, Case{9, 200, DecodeIssue::kBadLength},
                        Case{10, 0, DecodeIssue::kBadLength}, Case{10, 17, DecodeIssue::kBadLength},
                        Case{2, 2, DecodeIssue::kUnsupportedVersion}}) {
    Bytes stream = Patched(good, c.index, c.value, true);
    Append(stream, Encode(Header(1), {8}));
    const Decoded d = DecodeAll(stream);
    ASSERT_EQ(d.frames.size(), 1u) << "byte " << c.index << " = " << int{c.value};
    EXPECT_EQ(d.frames[0].sample(0, 0), 8);
    EXPECT_TRUE(d.frames[0].had_issue(c.issue)) << DecodeIssueName(c.issue);
    EXPECT_EQ(d.stats.bad_lengths + d.stats.unsupported_versions, 1u);
  }
}

TEST(BoardDecoder, SampleBeyondTheAdcRangeIsRejected) {
  // A 12-bit sample in a frame that claims 10 bits, CRCs correct: a sender bug, not noise.
  Bytes bad = Encode(Header(0, 1, 1, 12), {3000});
  bad = Patched(bad, 10, 10, true);
  Bytes stream = bad;
  Append(stream, Encode(Header(1), {8}));
  const Decoded d = DecodeAll(stream);
  ASSERT_EQ(d.frames.size(), 1u);
  EXPECT_EQ(d.stats.out_of_range, 1u);
  EXPECT_TRUE(d.frames[0].had_issue(DecodeIssue::kOutOfRange));
}

TEST(BoardDecoder, SequenceGapsRestartsAndWrap) {
  Bytes stream;
  for (std::uint32_t seq : {0u, 1u, 2u, 5u, 6u, 3u, 4u}) Append(stream, Encode(Header(seq), {0}));
  Decoded d = DecodeAll(stream);
  ASSERT_EQ(d.frames.size(), 7u);
  EXPECT_EQ(d.stats.sequence_gaps, 1u);
  EXPECT_EQ(d.stats.samples_lost, 2u);
  EXPECT_EQ(d.stats.frames_lost, 2u);
  EXPECT_EQ(d.frames[3].samples_lost_before, 2u);
  EXPECT_EQ(d.stats.sequence_restarts, 1u);  // 6 -> 3: went backwards
  EXPECT_TRUE(d.frames[5].had_issue(DecodeIssue::kSequenceRestart));

  stream.clear();
  for (std::uint32_t seq : {0xFFFFFFFEu, 0xFFFFFFFFu, 0u, 1u}) {
    Append(stream, Encode(Header(seq), {0}));
  }
  d = DecodeAll(stream);
  EXPECT_EQ(d.frames.size(), 4u);
  EXPECT_EQ(d.stats.sequence_gaps, 0u);
  EXPECT_EQ(d.stats.sequence_restarts, 0u);
}

TEST(BoardDecoder, SequenceCountsSamplesWhenFramesCarrySeveral) {
  Bytes stream;
  const std::vector<std::uint16_t> four(8, 1);  // 2 channels x 4 samples
  for (std::uint32_t seq : {0u, 4u, 8u, 16u}) Append(stream, Encode(Header(seq, 2, 4), four));
  const Decoded d = DecodeAll(stream);
  ASSERT_EQ(d.frames.size(), 4u);
  EXPECT_EQ(d.stats.samples_lost, 4u);
  EXPECT_EQ(d.stats.frames_lost, 1u);
  EXPECT_EQ(d.frames[3].samples_lost_before, 4u);
}

TEST(BoardDecoder, FormatChangeIsARestart) {
  Bytes stream;
  Append(stream, Encode(Header(0, 1), {0}));
  Append(stream, Encode(Header(1, 2), {0, 0}));
  const Decoded d = DecodeAll(stream);
  EXPECT_EQ(d.stats.sequence_restarts, 1u);
}

TEST(BoardDecoder, EverySingleBitFlipCostsExactlyTheFrameItHits) {
  Bytes clean;
  for (std::uint32_t seq = 0; seq < 3; ++seq) {
    Append(clean, Encode(Header(seq, 2, 1, 12), {static_cast<std::uint16_t>(100 + seq), 4000}));
  }
  const std::size_t frame_size = FrameSize(2, 1);
  for (std::size_t bit = 0; bit < frame_size * 8; ++bit) {
    Bytes stream = clean;
    stream[frame_size + bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    const Decoded d = DecodeAll(stream);
    ASSERT_EQ(d.frames.size(), 2u) << "bit " << bit;
    EXPECT_EQ(d.frames[0].header.seq, 0u);
    EXPECT_EQ(d.frames[1].header.seq, 2u);
    EXPECT_EQ(d.frames[1].sample(0, 0), 102);
    EXPECT_EQ(d.stats.frames_lost, 1u);
    EXPECT_EQ(d.stats.bytes_in_frames, 2 * frame_size);
    EXPECT_NE(d.frames[1].issues_before & ~(1u << static_cast<unsigned>(DecodeIssue::kSequenceGap)),
              0u)
        << "the decoder must say what it dropped (bit " << bit << ")";
  }
}

TEST(BoardDecoder, RecoversEveryFrameFromRandomGarbageBetweenThem) {
  Rng rng(2024);
  Bytes stream;
  std::vector<std::uint16_t> values;
  for (std::uint32_t seq = 0; seq < 2000; ++seq) {
    const std::size_t garbage = rng.NextU64() % 40;
    for (std::size_t i = 0; i < garbage; ++i) {
      // Plenty of sync bytes in the garbage, so false headers are tried too.
      const std::uint64_t r = rng.NextU64();
      stream.push_back(r % 4 == 0   ? kSync0
                       : r % 4 == 1 ? kSync1
                                    : static_cast<std::uint8_t>(r >> 8));
    }
    values.push_back(static_cast<std::uint16_t>(rng.NextU64() % 1024));
    Append(stream, Encode(Header(seq), {values.back()}));
  }
  const Decoded d = DecodeAll(stream, 13);
  ASSERT_EQ(d.frames.size(), 2000u);
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    ASSERT_EQ(d.frames[i].header.seq, i);
    ASSERT_EQ(d.frames[i].sample(0, 0), values[i]);
  }
  EXPECT_EQ(d.stats.sequence_gaps, 0u);
  EXPECT_GT(d.stats.garbage_bytes, 10000u);
}

TEST(BoardDecoder, PureNoiseYieldsNoFrames) {
  Rng rng(99);
  Bytes noise(200000);
  for (auto& b : noise) b = static_cast<std::uint8_t>(rng.NextU64());
  const Decoded d = DecodeAll(noise, 101);
  EXPECT_TRUE(d.frames.empty());
  EXPECT_EQ(d.stats.bytes_discarded, noise.size());
}

TEST(BoardDecoder, ResetForgetsEverything) {
  FrameDecoder decoder;
  const Bytes frame = Encode(Header(9), {1});
  decoder.Feed(frame.data(), 5);
  decoder.Reset();
  EXPECT_EQ(decoder.buffered(), 0u);
  EXPECT_EQ(decoder.stats().bytes_fed, 0u);
  decoder.Feed(frame.data(), frame.size());
  Frame out;
  ASSERT_TRUE(decoder.Next(out));
  EXPECT_EQ(out.header.seq, 9u);
}

TEST(BoardDecoder, FeedTakesOnlyWhatFitsAndNextMakesRoom) {
  Bytes stream;
  for (std::uint32_t seq = 0; seq < 400; ++seq) Append(stream, Encode(Header(seq), {1}));
  FrameDecoder decoder;
  const std::size_t taken = decoder.Feed(stream.data(), stream.size());
  EXPECT_LT(taken, stream.size());
  Frame frame;
  std::size_t frames = 0;
  std::size_t offset = taken;
  while (true) {
    while (decoder.Next(frame)) ++frames;
    if (offset == stream.size()) break;
    const std::size_t more = decoder.Feed(stream.data() + offset, stream.size() - offset);
    ASSERT_GT(more, 0u);
    offset += more;
  }
  EXPECT_EQ(frames, 400u);
}

TEST(BoardDecoder, IssueNamesAreDistinct) {
  for (int i = 0; i < kDecodeIssueCount; ++i) {
    for (int j = i + 1; j < kDecodeIssueCount; ++j) {
      EXPECT_STRNE(DecodeIssueName(static_cast<DecodeIssue>(i)),
                   DecodeIssueName(static_cast<DecodeIssue>(j)));
    }
  }
}

}  // namespace
}  // namespace tentacle::board
