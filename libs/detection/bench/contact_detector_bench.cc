// Cost of ContactDetector::Update per sample (target: well under 100 ns), over a seeded signal
// at the default grid rate that cycles through every phase, in the plain and robust modes and
// for the running-median lengths, plus the armed steady state alone (the common case while a
// motion lasts) and the same signal with jitter and 5-30 ms gaps (the catch-up steps).
// Every loop over the signal moves its times on by the signal's length, so time keeps rising
// (a time that went back would advance nothing, or restart the detector).
#include <benchmark/benchmark.h>

#include <chrono>
#include <random>
#include <vector>

#include "synthetic_current.h"
#include "tentacle/detection/contact_detector.h"

namespace tentacle::detection {
namespace {

constexpr double kSignalS = 4.0;

// 4 s: idle, start, settling, baseline, armed, contact, then the loop starts over with a stop.
const std::vector<synthetic::Sample>& Signal() {
  static const std::vector<synthetic::Sample> samples = [] {
    synthetic::Scenario s;
    s.seed = 2024;
    s.rate_hz = ContactDetectorConfig{}.sample_rate_hz;
    s.duration_s = kSignalS;
    s.current_ma = [](double t) {
      return synthetic::MotionCurrentMa(t, 0.5) + synthetic::ContactRiseMa(t, 2.0, 1000.0);
    };
    s.velocity_rad_s = [](double t) { return synthetic::Window(t, 0.5, 3.9, 1.0); };
    return synthetic::Render(s);
  }();
  return samples;
}

// The same with +-0.4 periods of jitter and a gap of 5, 10, 20 or 30 ms every 100 ms.
const std::vector<synthetic::Sample>& IrregularSignal() {
  static const std::vector<synthetic::Sample> samples = [] {
    std::mt19937 rng(7);
    const double period_s = 1.0 / ContactDetectorConfig{}.sample_rate_hz;
    std::uniform_real_distribution<double> jitter(-0.4 * period_s, 0.4 * period_s);
    constexpr std::size_t kGaps[] = {5, 10, 20, 30};
    std::vector<synthetic::Sample> out;
    const auto& uniform = Signal();
    for (std::size_t i = 0; i < uniform.size(); ++i) {
      if (i % 100 > 0 && i % 100 < kGaps[(i / 100) % 4]) continue;
      synthetic::Sample s = uniform[i];
      if (i > 0) s.t_s += jitter(rng);
      out.push_back(s);
    }
    return out;
  }();
  return samples;
}

// Runs `samples` over and over, lap after lap in time.
void RunLaps(benchmark::State& state, ContactDetector& detector,
             const std::vector<synthetic::Sample>& samples) {
  std::size_t i = 0;
  double offset_s = 0.0;
  int detections = 0;
  for (auto _ : state) {
    const auto& s = samples[i];
    auto d = detector.Update(s.t_s + offset_s, s.current_ma, s.velocity_rad_s);
    detections += d.has_value() ? 1 : 0;
    benchmark::DoNotOptimize(d);
    if (++i == samples.size()) {
      i = 0;
      offset_s += kSignalS;
    }
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["detections"] = detections;
}

void BM_UpdateWholeMotion(benchmark::State& state) {
  ContactDetectorConfig config;
  config.robust = state.range(0) != 0;
  config.median_samples = static_cast<int>(state.range(1));
  config.motion_compensation = state.range(2) != 0;
  ContactDetector detector(config);
  RunLaps(state, detector, Signal());
}
BENCHMARK(BM_UpdateWholeMotion)
    ->ArgNames({"robust", "median", "compensation"})
    ->Args({0, 3, 1})
    ->Args({1, 3, 1})
    ->Args({0, 1, 1})
    ->Args({0, 7, 1})
    ->Args({0, 3, 0});

// Jitter and gaps: a sample after a gap steps through it (and waits for the bridge).
void BM_UpdateIrregular(benchmark::State& state) {
  ContactDetector detector{ContactDetectorConfig{}};
  RunLaps(state, detector, IrregularSignal());
}
BENCHMARK(BM_UpdateIrregular);

void BM_UpdateArmed(benchmark::State& state) {
  ContactDetector detector{ContactDetectorConfig{}};
  const auto& samples = Signal();
  // Run into the armed phase (contact at 2.0 s, armed from 1.5 s), then loop over armed samples
  // up to 1.9 s, before the contact, each loop later in time by its length.
  std::size_t i = 0;
  while (detector.phase() != Phase::kArmed) {
    const auto& s = samples[i++];
    detector.Update(s.t_s, s.current_ma, s.velocity_rad_s);
  }
  const std::size_t first = i;
  std::size_t last = first;
  while (samples[last].t_s < 1.9) ++last;
  const double loop_s = samples[last].t_s - samples[first].t_s;
  double offset_s = 0.0;
  for (auto _ : state) {
    const auto& s = samples[i];
    auto d = detector.Update(s.t_s + offset_s, s.current_ma, s.velocity_rad_s);
    benchmark::DoNotOptimize(d);
    if (++i == last) {
      i = first;
      offset_s += loop_s;
    }
  }
  state.SetItemsProcessed(state.iterations());
  if (detector.phase() != Phase::kArmed) state.SkipWithError("left the armed phase");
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
