// Proves the per-sample path never touches the heap: this binary replaces the global operator
// new/delete with counting versions and asserts that thousands of Update() calls after
// construction (through every phase: idle, settling, baseline and its statistics, armed,
// detection, stop, reversal, lost readings) allocate nothing.
#include <gtest/gtest.h>

#include <cmath>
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

TEST(ContactDetectorHeap, CountingAllocatorSeesAllocations) {
  // The counter must be live, or the zero below proves nothing.
  const testing::AllocationCounter counter;
  void* p = ::operator new(64);  // a call, not a new-expression, so it cannot be elided
  ::operator delete(p);
  std::vector<double> v(100);
  EXPECT_GE(counter.count(), 2u);
}

TEST(ContactDetectorHeap, UpdateNeverAllocates) {
  const auto samples = EveryPhase();
  for (const bool compensated : {false, true}) {
    for (const bool robust : {false, true}) {
      ContactDetectorConfig config;
      config.robust = robust;
      config.motion_compensation = compensated;
      for (const int median : {1, 3, 7}) {
        config.median_samples = median;
        ContactDetector detector(config);  // allocates its buffers here, before counting
        int detections = 0;
        const testing::AllocationCounter counter;
        for (const auto& s : samples) {
          if (detector.Update(s.t_s, s.current_ma, s.velocity_rad_s)) ++detections;
        }
        detector.Reset();
        for (const auto& s : samples) {
          if (detector.Update(s.t_s, s.current_ma, s.velocity_rad_s)) ++detections;
        }
        const std::size_t allocations = counter.count();
        EXPECT_EQ(allocations, 0u) << "compensated=" << compensated << " robust=" << robust
                                   << " median=" << median << " over "
                                   << 2 * samples.size() << " samples";
        EXPECT_EQ(detections, 4) << "compensated=" << compensated << " robust=" << robust
                                 << " median=" << median
                                 << ": every phase must have been exercised";
        EXPECT_GT(detector.invalid_samples(), 0);
      }
    }
  }
}

}  // namespace
}  // namespace tentacle::detection
