// Cost of ContactDetector::Update per sample (target: well under 100 ns), over a seeded signal
// that cycles through every phase, in the plain and robust modes and for the running-median
// lengths, plus the armed steady state alone (the common case while a motion lasts).
#include <benchmark/benchmark.h>

#include <chrono>
#include <vector>

#include "synthetic_current.h"
#include "tentacle/detection/contact_detector.h"

namespace tentacle::detection {
namespace {

// 4 s: idle, start, settling, baseline, armed, contact, then the loop starts over with a stop.
const std::vector<synthetic::Sample>& Signal() {
  static const std::vector<synthetic::Sample> samples = [] {
    synthetic::Scenario s;
    s.seed = 2024;
    s.current_ma = [](double t) {
      return synthetic::MotionCurrentMa(t, 0.5) + synthetic::ContactRiseMa(t, 2.0, 1000.0);
    };
    s.velocity_rad_s = [](double t) { return synthetic::Window(t, 0.5, 3.9, 1.0); };
    return synthetic::Render(s);
  }();
  return samples;
}

void BM_UpdateWholeMotion(benchmark::State& state) {
  ContactDetectorConfig config;
  config.robust = state.range(0) != 0;
  config.median_samples = static_cast<int>(state.range(1));
  ContactDetector detector(config);
  const auto& samples = Signal();
  std::size_t i = 0;
  int detections = 0;
  for (auto _ : state) {
    const auto& s = samples[i];
    auto d = detector.Update(s.t_s, s.current_ma, s.velocity_rad_s);
    detections += d.has_value() ? 1 : 0;
    benchmark::DoNotOptimize(d);
    if (++i == samples.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["detections"] = detections;
}
BENCHMARK(BM_UpdateWholeMotion)
    ->ArgNames({"robust", "median"})
    ->Args({0, 3})
    ->Args({1, 3})
    ->Args({0, 1})
    ->Args({0, 7});

void BM_UpdateArmed(benchmark::State& state) {
  ContactDetector detector{ContactDetectorConfig{}};
  const auto& samples = Signal();
  // Run into the armed phase (contact at 2.0 s, armed from 1.2 s), then loop over armed samples.
  std::size_t i = 0;
  while (detector.phase() != Phase::kArmed) {
    const auto& s = samples[i++];
    detector.Update(s.t_s, s.current_ma, s.velocity_rad_s);
  }
  const std::size_t first = i;
  const std::size_t last = 950;  // 1.9 s, before the contact
  for (auto _ : state) {
    const auto& s = samples[i];
    auto d = detector.Update(s.t_s, s.current_ma, s.velocity_rad_s);
    benchmark::DoNotOptimize(d);
    if (++i == last) i = first;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_UpdateArmed);

// The one expensive sample of a motion: the last baseline sample, which computes the statistics
// (two passes, or two nth_element calls when robust) over the whole window. Timed by hand around
// that one call, because PauseTiming()/ResumeTiming() cost more than the call itself.
void BM_BaselineCompletionSample(benchmark::State& state) {
  ContactDetectorConfig config;
  config.robust = state.range(0) != 0;
  const auto& samples = Signal();
  // Index of the sample that completes the baseline.
  std::size_t last = 0;
  {
    ContactDetector probe(config);
    while (probe.phase() != Phase::kArmed) {
      const auto& s = samples[last++];
      probe.Update(s.t_s, s.current_ma, s.velocity_rad_s);
    }
    --last;
  }
  for (auto _ : state) {
    ContactDetector detector(config);
    for (std::size_t i = 0; i < last; ++i) {
      const auto& s = samples[i];
      detector.Update(s.t_s, s.current_ma, s.velocity_rad_s);
    }
    const auto& s = samples[last];
    const auto start = std::chrono::steady_clock::now();
    auto d = detector.Update(s.t_s, s.current_ma, s.velocity_rad_s);
    benchmark::DoNotOptimize(d);
    const auto stop = std::chrono::steady_clock::now();
    state.SetIterationTime(std::chrono::duration<double>(stop - start).count());
    if (detector.phase() != Phase::kArmed) state.SkipWithError("did not arm");
  }
}
BENCHMARK(BM_BaselineCompletionSample)->ArgName("robust")->Arg(0)->Arg(1)->UseManualTime();

}  // namespace
}  // namespace tentacle::detection

BENCHMARK_MAIN();
