// The hot paths allocate nothing: decoding a stream frame by frame (with damage in it) and
// producing synthetic samples. tentacle::alloc_counter counts every global operator new of this
// binary.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "alloc_counter.h"
#include "tentacle/board/emg_synth.h"
#include "tentacle/board/frame.h"

namespace tentacle::board {
namespace {

TEST(CountingAllocator, SeesAnAllocation) {
  // The counter works in this binary, so the zeros below mean something.
  EXPECT_GE(tentacle::testing::AllocationsOfAProbe(), 1u);
}

TEST(BoardAlloc, DecoderAllocatesNothingPerFrame) {
  std::vector<std::uint8_t> stream;
  FrameHeader header;
  header.channel_count = 4;
  const std::uint16_t samples[4] = {1, 2, 3, 4};
  for (std::uint32_t seq = 0; seq < 5000; ++seq) {
    header.seq = seq;
    FrameBuffer frame;
    ASSERT_TRUE(EncodeFrame(header, samples, frame));
    if (seq % 97 == 0) frame.bytes[13] ^= 1;     // bad CRC
    if (seq % 101 == 0) stream.push_back(0x33);  // garbage
    stream.insert(stream.end(), frame.bytes.begin(),
                  frame.bytes.begin() + static_cast<long>(frame.size));
  }
  FrameDecoder decoder;
  Frame out;
  std::size_t frames = 0;
  const tentacle::testing::AllocationCounter counter;
  for (std::size_t offset = 0; offset < stream.size();) {
    offset +=
        decoder.Feed(stream.data() + offset, std::min<std::size_t>(29, stream.size() - offset));
    while (decoder.Next(out)) ++frames;
  }
  while (decoder.Flush(out)) ++frames;
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_GT(frames, 4900u);
}

TEST(BoardAlloc, SynthAllocatesNothingPerSample) {
  SynthSettings settings;
  settings.channel_count = 8;
  settings.artefact_rate_per_s = 5;
  settings.fatigue_per_s = 0.01;
  for (int c = 0; c < 8; ++c) {
    ActivationPhase phase;
    phase.duration_s = 0.5;
    phase.end_activation = 1.0;
    phase.channel = c;
    settings.phases.push_back(phase);
    settings.phases.push_back(phase);
  }
  EmgSynth synth(settings);
  std::uint16_t counts[8];
  double analog[8];
  FrameHeader header;
  header.channel_count = 8;
  FrameBuffer frame;
  const tentacle::testing::AllocationCounter counter;
  for (std::uint32_t i = 0; i < 5000; ++i) {
    header.flags = synth.Next(counts, analog) ? kFlagClipped : 0;
    header.seq = i;
    EncodeFrame(header, counts, frame);
  }
  EXPECT_EQ(counter.count(), 0u);
}

}  // namespace
}  // namespace tentacle::board
