// Proves the per-sample path never touches the heap: this binary replaces the global operator
// new/delete with counting versions and asserts that thousands of Update() calls after
// construction (through every phase: idle, settling, baseline and its statistics, armed,
// detection, stop, reversal, lost readings) allocate nothing.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "synthetic_current.h"
#include "tentacle/detection/contact_detector.h"

namespace {

std::atomic<long> g_allocations{0};

void* CountedAlloc(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}

void* CountedAlignedAlloc(std::size_t size, std::align_val_t align) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const auto alignment = static_cast<std::size_t>(align);
  const std::size_t rounded = (size + alignment - 1) / alignment * alignment;
  if (void* p = std::aligned_alloc(alignment, rounded == 0 ? alignment : rounded)) return p;
  throw std::bad_alloc();
}

}  // namespace

void* operator new(std::size_t size) { return CountedAlloc(size); }
void* operator new[](std::size_t size) { return CountedAlloc(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return CountedAlloc(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return CountedAlloc(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new(std::size_t size, std::align_val_t align) {
  return CountedAlignedAlloc(size, align);
}
void* operator new[](std::size_t size, std::align_val_t align) {
  return CountedAlignedAlloc(size, align);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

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
  const long before = g_allocations.load();
  void* p = ::operator new(64);  // a call, not a new-expression, so it cannot be elided
  ::operator delete(p);
  std::vector<double> v(100);
  EXPECT_GE(g_allocations.load() - before, 2);
}

TEST(ContactDetectorHeap, UpdateNeverAllocates) {
  const auto samples = EveryPhase();
  for (const bool robust : {false, true}) {
    ContactDetectorConfig config;
    config.robust = robust;
    for (const int median : {1, 3, 7}) {
      config.median_samples = median;
      ContactDetector detector(config);  // allocates its buffers here, before counting
      int detections = 0;
      const long before = g_allocations.load();
      for (const auto& s : samples) {
        if (detector.Update(s.t_s, s.current_ma, s.velocity_rad_s)) ++detections;
      }
      detector.Reset();
      for (const auto& s : samples) {
        if (detector.Update(s.t_s, s.current_ma, s.velocity_rad_s)) ++detections;
      }
      const long allocations = g_allocations.load() - before;
      EXPECT_EQ(allocations, 0) << "robust=" << robust << " median=" << median << " over "
                                << 2 * samples.size() << " samples";
      EXPECT_EQ(detections, 4) << "robust=" << robust << " median=" << median
                               << ": every phase must have been exercised";
      EXPECT_GT(detector.invalid_samples(), 0);
    }
  }
}

}  // namespace
}  // namespace tentacle::detection
