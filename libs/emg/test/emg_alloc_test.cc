// Shows that the per-sample path allocates nothing: this test binary replaces the global
// operator new/delete with counting versions and asserts that thousands of Process() calls,
// through every branch (valid samples, NaN runs short and long, overflow resets, both envelope
// kinds, 16 channels), leave the count unchanged after construction.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "alloc_counter.h"
#include "tentacle/emg/emg_chain.h"

namespace tentacle::emg {
namespace {

// Written before the loop so generating the input allocates nothing inside it.
std::vector<double> Input(std::size_t n) {
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 80.0);
  std::vector<double> x(n);
  for (auto& v : x) v = 2048.0 + noise(rng);
  // Short and long NaN runs, infinities and an overflowing value, so every branch runs.
  for (std::size_t i = 1000; i < 1003; ++i) x[i] = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 2000; i < 2200; ++i) x[i] = std::numeric_limits<double>::quiet_NaN();
  x[3000] = std::numeric_limits<double>::infinity();
  x[4000] = DBL_MAX;
  return x;
}

TEST(CountingAllocator, SeesAnAllocation) {
  // The counter works in this binary, so the zeros below mean something.
  EXPECT_GE(testing::AllocationsOfAProbe(), 1u);
}

TEST(EmgChainAllocation, ProcessNeverAllocates) {
  const std::vector<double> x = Input(20000);
  for (EnvelopeKind kind : {EnvelopeKind::kMovingRms, EnvelopeKind::kLowPass}) {
    EmgChainConfig config;
    config.envelope = kind;
    config.notch_harmonics = 3;
    EmgChain chain(config);
    const testing::AllocationCounter counter;
    double sink = 0.0;
    for (double v : x) sink += chain.Process(v).envelope;
    EXPECT_EQ(counter.count(), 0u) << ToString(kind);
    EXPECT_GT(chain.resets(), 0u);  // the reset branch did run
    EXPECT_TRUE(std::isfinite(sink));
  }
}

TEST(EmgChainAllocation, MultiChannelProcessNeverAllocates) {
  constexpr std::size_t kChannels = MultiChannelEmgChain::kMaxChannels;
  const std::vector<double> x = Input(5000);
  std::vector<double> frames(x.size() * kChannels);
  for (std::size_t f = 0; f < x.size(); ++f) {
    for (std::size_t c = 0; c < kChannels; ++c)
      frames[f * kChannels + c] = x[f] + static_cast<double>(c);
  }
  std::vector<EmgSample> out(frames.size());
  MultiChannelEmgChain chain(kChannels);
  const testing::AllocationCounter counter;
  chain.ProcessBlock(frames.data(), x.size() / 2, out.data());
  for (std::size_t f = x.size() / 2; f < x.size(); ++f) {
    chain.Process(&frames[f * kChannels], &out[f * kChannels]);
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_TRUE(std::isfinite(out.back().envelope));
}

}  // namespace
}  // namespace tentacle::emg
