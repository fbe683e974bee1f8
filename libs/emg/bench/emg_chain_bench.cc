// The cost of the EMG chain per sample per channel (target: at most 100 ns, so 16 channels at
// 4 kHz take under 1 % of a core): one channel with each envelope, the default chain with three
// notches at 4 kHz, and 16 channels through MultiChannelEmgChain. The input is recorded-like
// noise on an ADC offset, generated before timing. The counter per_sample is the CPU time per
// sample per channel (printed with an SI prefix: "12.0n" is 12 ns).
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "tentacle/emg/emg_chain.h"

namespace tentacle::emg {
namespace {

constexpr std::size_t kInputSamples = 4096;  // a power of two: the index wraps with a mask

std::vector<double> Input(std::size_t n) {
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 80.0);
  std::vector<double> x(n);
  for (auto& v : x) v = 2048.0 + noise(rng);
  return x;
}

void SetPerSample(benchmark::State& state, std::size_t samples_per_iteration) {
  const auto samples = static_cast<double>(state.iterations() * samples_per_iteration);
  state.SetItemsProcessed(static_cast<std::int64_t>(samples));
  state.counters["per_sample"] =
      benchmark::Counter(samples, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void RunSingle(benchmark::State& state, const EmgChainConfig& config) {
  const std::vector<double> x = Input(kInputSamples);
  EmgChain chain(config);
  std::size_t i = 0;
  for (auto _ : state) {
    const EmgSample s = chain.Process(x[i]);
    benchmark::DoNotOptimize(s);
    i = (i + 1) & (kInputSamples - 1);
  }
  SetPerSample(state, 1);
}

void BM_ChainRms100ms(benchmark::State& state) { RunSingle(state, EmgChainConfig{}); }
BENCHMARK(BM_ChainRms100ms);

void BM_ChainLowPass5Hz(benchmark::State& state) {
  EmgChainConfig config;
  config.envelope = EnvelopeKind::kLowPass;
  RunSingle(state, config);
}
BENCHMARK(BM_ChainLowPass5Hz);

void BM_ChainThreeNotches4kHz(benchmark::State& state) {
  EmgChainConfig config;
  config.sample_rate_hz = 4000.0;
  config.notch_harmonics = 3;
  RunSingle(state, config);
}
BENCHMARK(BM_ChainThreeNotches4kHz);

// Zero input after one impulse: the case that would sink into subnormal numbers without the
// periodic flush.
void BM_ChainDecayingToZero(benchmark::State& state) {
  EmgChain chain;
  chain.Process(0.0);
  chain.Process(1000.0);
  for (auto _ : state) {
    const EmgSample s = chain.Process(0.0);
    benchmark::DoNotOptimize(s);
  }
  SetPerSample(state, 1);
}
BENCHMARK(BM_ChainDecayingToZero);

void BM_MultiChannel(benchmark::State& state) {
  const auto channels = static_cast<std::size_t>(state.range(0));
  const std::vector<double> x = Input(kInputSamples * channels);
  std::vector<EmgSample> out(channels);
  MultiChannelEmgChain chain(channels);
  std::size_t frame = 0;
  for (auto _ : state) {
    chain.Process(&x[frame * channels], out.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
    frame = (frame + 1) & (kInputSamples - 1);
  }
  SetPerSample(state, channels);
}
BENCHMARK(BM_MultiChannel)->Arg(1)->Arg(4)->Arg(16);

}  // namespace
}  // namespace tentacle::emg

BENCHMARK_MAIN();
