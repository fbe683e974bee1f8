// DeliveryBatcher's schedule (a delivery after a wait sleeps to the next tick, a backlog is taken
// at once, a schedule left behind restarts a period from now) and, on a real thread, what the
// kernel's count of voluntary switches makes of a wait and of a busy stretch.
#include "tentacle/recording/delivery_batcher.h"

#include <gtest/gtest.h>
#include <time.h>

#include <chrono>
#include <stdexcept>
#include <thread>

namespace tentacle::recording {
namespace {

using std::chrono::milliseconds;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kUs = 1'000;

TEST(DeliveryBatcher, ADeliveryAfterAWaitSleepsToTheNextTick) {
  DeliveryBatcher batcher(milliseconds(10));
  const std::int64_t tick = batcher.SleepUntil(true, kMs);
  EXPECT_EQ(tick, 11 * kMs);  // the first: a period from now
  // Woken at the tick: 40 samples that waited meanwhile, taken without a wait.
  for (int i = 0; i < 40; ++i) EXPECT_EQ(batcher.SleepUntil(false, tick + i * 20 * kUs), 0) << i;
  // Drained; the thread waited for the next one, 1 ms after the tick: sleep to the next tick.
  EXPECT_EQ(batcher.SleepUntil(true, tick + kMs), tick + 10 * kMs);
  EXPECT_EQ(batcher.sleeps(), 2u);
}

TEST(DeliveryBatcher, AScheduleLeftBehindRestartsAPeriodFromNow) {
  DeliveryBatcher batcher(milliseconds(10));
  ASSERT_EQ(batcher.SleepUntil(true, kMs), 11 * kMs);
  // A backlog kept the thread busy until 31 ms; then it waited.
  EXPECT_EQ(batcher.SleepUntil(true, 31 * kMs), 41 * kMs);
}

TEST(DeliveryBatcher, RefusesAPeriodThatIsNotPositive) {
  EXPECT_THROW(DeliveryBatcher(milliseconds(0)), std::invalid_argument);
}

std::int64_t Now() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
}

TEST(DeliveryBatcher, SleepsAfterAWaitAndNotAfterWork) {
  DeliveryBatcher batcher(milliseconds(20));
  const std::int64_t start = Now();
  batcher.AfterDelivery(start);        // the first delivery counts as one after a wait
  EXPECT_GE(Now() - start, 20 * kMs);  // never less; how much more is the scheduler's
  EXPECT_EQ(batcher.sleeps(), 1u);
  // Deliveries back to back (a backlog): no sleep, whatever the time between them.
  for (int i = 0; i < 100; ++i) batcher.AfterDelivery(Now());
  EXPECT_EQ(batcher.sleeps(), 1u);
  // The thread waits (a sleep stands in for the transport's wait): the next delivery sleeps.
  std::this_thread::sleep_for(milliseconds(1));
  batcher.AfterDelivery(Now());
  EXPECT_EQ(batcher.sleeps(), 2u);
  // A pause as long without a wait (a busy thread, or one preempted): no sleep.
  const std::int64_t busy_from = Now();
  while (Now() - busy_from < 2 * kMs) {
  }
  batcher.AfterDelivery(busy_from);
  EXPECT_EQ(batcher.sleeps(), 2u);
}

}  // namespace
}  // namespace tentacle::recording
