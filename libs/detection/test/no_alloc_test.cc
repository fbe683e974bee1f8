// Proves the per-sample path never touches the heap: this binary replaces the global operator
// new/delete with counting versions and asserts that thousands of Update() calls after
// construction (through every phase: idle, settling, baseline and its statistics, armed,
// detection, stop, reversal, lost readings) allocate nothing, with uniform, jittered and gappy
// sample times (bridged gaps, a gap over max_gap_s, times that do not increase).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "alloc_counter.h"
#include "synthetic_current.h"
#include "tentacle/detection/contact_detector.h"

namespace tentacle::detection {
namespace {

// Forward with a contact, a stop, forward again, then a reversal with a contact; NaN readings.
std::vector<synthetic::Sample> EveryPhase() {
  synthetic::Scenario s;
  s.seed = 17;
  s.duration_s = 9.0;
  s.current_ma = [](double t) {
    if (t < 3.0) return synthetic::MotionCurrentMa(t, 0.5) + synthetic::ContactRiseMa(t, 2.0, 1e3);
    if (t < 5.5) return synthetic::MotionCurrentMa(t, 3.5);
    return -synthetic::MotionCurrentMa(t, 5.5) - synthetic::ContactRiseMa(t, 7.5, 1e3);
  };
  s.velocity_rad_s = [](double t) {
    return synthetic::Window(t, 0.5, 3.0, 1.0) + synthetic::Window(t, 3.5, 5.5, 1.0) +
           synthetic::Window(t, 5.5, 99.0, -1.0);
  };
  auto samples = synthetic::Render(s);
  for (std::size_t i = 3; i < samples.size(); i += 97) samples[i].current_ma = std::nan("");
  return samples;
}

// The paper's rule on the signal's 500 Hz grid: the configuration the detection count is for.
ContactDetectorConfig Paper500() {
  ContactDetectorConfig config = PaperRule();
  config.sample_rate_hz = 500.0;
  return config;
}

// The same samples at irregular times: +-0.4 periods of jitter, 5-30 ms gaps, a 0.3 s gap (over
// max_gap_s), bursts of reads within one period, and repeated and earlier times.
std::vector<synthetic::Sample> Irregular(std::vector<synthetic::Sample> samples) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> jitter(-0.8e-3, 0.8e-3);
  std::vector<synthetic::Sample> out;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    synthetic::Sample s = samples[i];
    const std::size_t gap = 3 + 4 * ((i / 211) % 4);  // 3-15 samples missing: 8-32 ms
    if (i % 211 < gap) continue;
    if (i >= 2600 && i < 2750) continue;  // 0.3 s: restarts the motion
    s.t_s += i % 2 == 0 ? jitter(rng) : 0.0;
    if (!out.empty() && i % 97 == 50) s.t_s = out.back().t_s;          // a repeated time
    if (!out.empty() && i % 89 == 40) s.t_s = out.back().t_s - 0.01;   // an earlier one
    if (!out.empty() && i % 53 == 7) s.t_s = out.back().t_s + 0.1e-3;  // a burst
    out.push_back(s);
  }
  return out;
}

TEST(ContactDetectorHeap, CountingAllocatorSeesAllocations) {
  // The counter must be live, or the zero below proves nothing.
  const testing::AllocationCounter counter;
  void* p = ::operator new(64);  // a call, not a new-expression, so it cannot be elided
  ::operator delete(p);
  std::vector<double> v(100);
  EXPECT_GE(counter.count(), 2u);
}

TEST(ContactDetectorHeap, UpdateNeverAllocates) {
  const auto uniform = EveryPhase();
  const auto irregular = Irregular(uniform);
  // Paper500() steps one grid point per uniform sample; the defaults' 1 kHz grid steps two,
  // interpolated, on every call.
  for (const ContactDetectorConfig& base : {Paper500(), ContactDetectorConfig{}}) {
    for (const bool compensated : {false, true}) {
      for (const bool robust : {false, true}) {
        ContactDetectorConfig config = base;
        config.robust = robust;
        config.motion_compensation = compensated;
        for (const int median : {1, 3, 7}) {
          config.median_samples = median;
          for (const auto* samples : {&uniform, &irregular}) {
            const bool is_uniform = samples == &uniform;
            const std::string what = std::string(is_uniform ? "uniform" : "irregular") +
                                     " rate=" + std::to_string(config.sample_rate_hz) +
                                     " compensated=" + std::to_string(compensated) +
                                     " robust=" + std::to_string(robust) +
                                     " median=" + std::to_string(median);
            ContactDetector detector(config);  // allocates its buffers here, before counting
            int detections = 0;
            const testing::AllocationCounter counter;
            for (const auto& s : *samples) {
              if (detector.Update(s.t_s, s.current_ma, s.velocity_rad_s)) ++detections;
            }
            detector.Reset();
            for (const auto& s : *samples) {
              if (detector.Update(s.t_s, s.current_ma, s.velocity_rad_s)) ++detections;
            }
            const std::size_t allocations = counter.count();
            EXPECT_EQ(allocations, 0u) << what << " over " << 2 * samples->size() << " samples";
            // Every phase must have been exercised: both contacts of both passes.
            if (is_uniform && base.sample_rate_hz == 500.0) {
              EXPECT_EQ(detections, 4) << what;
            } else {
              EXPECT_GE(detections, 2) << what;
            }
            EXPECT_GT(detector.invalid_samples(), 0) << what;
            if (!is_uniform) {
              EXPECT_GT(detector.gaps(), 0) << what;
            }
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace tentacle::detection
