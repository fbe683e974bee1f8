// Unit tests of the transport's statistics: percentiles, gap counting, deadlines, rate.
#include <gtest/gtest.h>

#include <vector>

#include "tentacle/telemetry/deadline_counter.h"
#include "tentacle/telemetry/latency_window.h"
#include "tentacle/telemetry/rate_meter.h"
#include "tentacle/telemetry/sequence_tracker.h"

namespace tentacle::telemetry {
namespace {

constexpr std::int64_t kMs = 1'000'000;

TEST(Quantile, NearestRankOnKnownSet) {
  std::vector<double> values;
  for (int i = 1; i <= 100; ++i) values.push_back(101 - i);  // 100..1, unsorted order
  EXPECT_DOUBLE_EQ(Quantile(values, 0.5), 50.0);
  EXPECT_DOUBLE_EQ(Quantile(values, 0.99), 99.0);
  EXPECT_DOUBLE_EQ(Quantile(values, 1.0), 100.0);
  EXPECT_DOUBLE_EQ(Quantile(values, 0.0), 1.0);
  std::vector<double> empty;
  EXPECT_DOUBLE_EQ(Quantile(empty, 0.5), 0.0);
}

TEST(LatencyWindow, SummarizesOnlyTheWindow) {
  LatencyWindow window(1000, 1000 * kMs);
  // 500 old samples at 1000 us, then 100 recent ones at 10..1000 us.
  for (int i = 0; i < 500; ++i) window.Add(i * kMs, 1000.0);
  const std::int64_t recent = 5000 * kMs;
  for (int i = 1; i <= 100; ++i) window.Add(recent + i * kMs, 10.0 * i);
  LatencySummary s = window.Summarize(recent + 100 * kMs);
  EXPECT_EQ(s.count, 100u);
  EXPECT_DOUBLE_EQ(s.p50_us, 500.0);
  EXPECT_DOUBLE_EQ(s.p99_us, 990.0);
  EXPECT_DOUBLE_EQ(s.max_us, 1000.0);
  // Long after: nothing in the window.
  EXPECT_EQ(window.Summarize(recent + 10'000 * kMs).count, 0u);
}

TEST(LatencyWindow, RingOverwritesOldest) {
  LatencyWindow window(10, 1'000'000 * kMs);
  for (int i = 0; i < 25; ++i) window.Add(i * kMs, static_cast<double>(i));
  LatencySummary s = window.Summarize(100 * kMs);
  EXPECT_EQ(s.count, 10u);
  EXPECT_DOUBLE_EQ(s.max_us, 24.0);
  EXPECT_DOUBLE_EQ(s.p50_us, 19.0);  // values 15..24, nearest rank 5 -> 19
}

TEST(SequenceTracker, CountsGapsPerWriter) {
  SequenceTracker tracker;
  EXPECT_EQ(tracker.Observe(1, 1), 0u);
  EXPECT_EQ(tracker.Observe(1, 2), 0u);
  EXPECT_EQ(tracker.Observe(1, 5), 2u);    // 3 and 4 lost
  EXPECT_EQ(tracker.Observe(2, 100), 0u);  // first from writer 2: nothing to compare
  EXPECT_EQ(tracker.Observe(2, 101), 0u);
  EXPECT_EQ(tracker.Observe(1, 6), 0u);
  EXPECT_EQ(tracker.Observe(2, 110), 8u);
  EXPECT_EQ(tracker.lost_total(), 10u);
  EXPECT_EQ(tracker.received_total(), 7u);
}

TEST(SequenceTracker, RestartedWriterIsNotALoss) {
  SequenceTracker tracker;
  tracker.Observe(7, 1000);
  EXPECT_EQ(tracker.Observe(7, 1), 0u);
  EXPECT_EQ(tracker.out_of_order_total(), 1u);
  EXPECT_EQ(tracker.Observe(7, 2), 0u);
  tracker.Forget(7);
  EXPECT_EQ(tracker.Observe(7, 50), 0u);
  EXPECT_EQ(tracker.lost_total(), 0u);
}

TEST(SequenceTracker, ForgetsLeastRecentBeyondCapacity) {
  SequenceTracker tracker;
  for (std::uint64_t s = 0; s < SequenceTracker::kMaxSources + 4; ++s) tracker.Observe(s, 1);
  // Source 0 was evicted: its next sample is a "first" again, no loss counted.
  EXPECT_EQ(tracker.Observe(0, 10), 0u);
  // The most recent source is still tracked.
  EXPECT_EQ(tracker.Observe(SequenceTracker::kMaxSources + 3, 3), 1u);
}

TEST(DeadlineCounter, PausedPublisherMissesGapOverPeriod) {
  DeadlineCounter counter(2 * kMs);
  std::int64_t t = 0;
  for (int i = 0; i < 100; ++i) EXPECT_EQ(counter.OnSample(t += kMs), 0u);
  // A 100 ms pause (SIGSTOP) at 1 kHz under a 2 ms deadline.
  EXPECT_EQ(counter.Total(t + 50 * kMs), 25u);  // open gap counted while it lasts
  EXPECT_EQ(counter.OnSample(t += 100 * kMs), 50u);
  EXPECT_EQ(counter.Total(t), 50u);
  EXPECT_EQ(counter.OnSample(t += kMs), 0u);
}

TEST(DeadlineCounter, TotalIsMonotonicAndDisarmStopsCounting) {
  DeadlineCounter counter(10 * kMs);
  counter.OnSample(0);
  std::uint64_t previous = 0;
  for (std::int64_t now = 0; now < 200 * kMs; now += 3 * kMs) {
    std::uint64_t total = counter.Total(now);
    EXPECT_GE(total, previous);
    previous = total;
  }
  counter.Disarm(200 * kMs);
  EXPECT_EQ(counter.Total(10'000 * kMs), 20u);  // frozen once the writer is gone
  EXPECT_FALSE(counter.armed());
  EXPECT_EQ(counter.OnSample(20'000 * kMs), 0u);  // restart: the silence is not a miss
}

TEST(DeadlineCounter, NoDeadlineNeverMisses) {
  DeadlineCounter counter(0);
  counter.OnSample(0);
  EXPECT_EQ(counter.OnSample(1'000'000 * kMs), 0u);
}

TEST(RateMeter, RateOverInterval) {
  RateMeter meter;
  meter.Start(0);
  meter.Count(500);
  EXPECT_DOUBLE_EQ(meter.Sample(500 * kMs), 1000.0);
  meter.Count(10);
  EXPECT_DOUBLE_EQ(meter.Sample(1500 * kMs), 10.0);
  EXPECT_EQ(meter.total(), 510u);
  EXPECT_DOUBLE_EQ(meter.Sample(1500 * kMs), 0.0);  // zero interval
}

}  // namespace
}  // namespace tentacle::telemetry
