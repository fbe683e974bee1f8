// DeliveryBatcher: the tick arithmetic, the thread's voluntary switches and the sleep
// (delivery_batcher.h).
#include "tentacle/recording/delivery_batcher.h"

#include <sys/resource.h>
#include <time.h>

#include <cerrno>
#include <stdexcept>

namespace tentacle::recording {
namespace {

std::int64_t MonotonicNowNs() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

// Times the calling thread gave up the CPU itself (waits, sleeps); preemptions are not counted.
std::int64_t VoluntarySwitches() {
  rusage usage{};
  getrusage(RUSAGE_THREAD, &usage);
  return usage.ru_nvcsw;
}

}  // namespace

DeliveryBatcher& DeliveryBatcher::ForThisThread(std::chrono::nanoseconds period) {
  thread_local DeliveryBatcher batcher{period};
  return batcher;
}

DeliveryBatcher::DeliveryBatcher(std::chrono::nanoseconds period) : period_ns_(period.count()) {
  if (period_ns_ <= 0) throw std::invalid_argument("DeliveryBatcher: the period must be positive");
}

std::int64_t DeliveryBatcher::SleepUntil(bool waited, std::int64_t now_ns) {
  if (!waited) return 0;
  // The next tick of the schedule; when the schedule is behind (a long backlog, or the first
  // delivery), a full period from now, so that a batch always has a period to gather.
  std::int64_t tick = tick_ns_ + period_ns_;
  if (tick_ns_ == 0 || tick <= now_ns) tick = now_ns + period_ns_;
  tick_ns_ = tick;
  ++sleeps_;
  return tick;
}

void DeliveryBatcher::AfterDelivery(std::int64_t start_ns) {
  bool waited = false;
  if (voluntary_switches_ < 0 || start_ns - last_end_ns_ >= kMinWaitNs) {
    const std::int64_t switches = VoluntarySwitches();
    waited = voluntary_switches_ < 0 || switches != voluntary_switches_;
    voluntary_switches_ = switches;
  }
  const std::int64_t now = MonotonicNowNs();
  const std::int64_t until = SleepUntil(waited, now);
  last_end_ns_ = now;
  if (until == 0) return;
  timespec at{};
  at.tv_sec = static_cast<time_t>(until / 1'000'000'000);
  at.tv_nsec = static_cast<long>(until % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &at, nullptr) == EINTR) {
  }
  voluntary_switches_ = VoluntarySwitches();  // the sleep itself is not a wait for data
  last_end_ns_ = MonotonicNowNs();
}

}  // namespace tentacle::recording
