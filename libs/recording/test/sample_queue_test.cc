// Unit tests of the recorder's hand-over queue: order and content through many wrap-arounds,
// drops counted (never blocking) when full, log times stamped in queue order from several
// threads, no allocation in Push or in a steady-state Pop, Wake ending a wait, and Prefault.
#include "tentacle/recording/sample_queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "alloc_counter.h"

namespace tentacle::recording {
namespace {

std::atomic<std::uint64_t> fake_now{0};
std::uint64_t FakeClock() { return ++fake_now; }

std::vector<std::uint8_t> Payload(std::size_t size, std::uint8_t seed) {
  std::vector<std::uint8_t> bytes(size);
  for (std::size_t i = 0; i < size; ++i) bytes[i] = static_cast<std::uint8_t>(seed + i * 7);
  return bytes;
}

TEST(SampleQueue, KeepsOrderAndBytesThroughManyWrapArounds) {
  SampleQueue queue(4096, &FakeClock);
  SampleQueue::Item item;
  std::uint64_t last_log_time = 0;
  // Sizes that leave every kind of rest at the ring's end (none, shorter than a record, longer).
  for (std::uint32_t i = 0; i < 2100; ++i) {
    const std::size_t size = (i * 37) % 700;
    const auto bytes = Payload(size, static_cast<std::uint8_t>(i));
    ASSERT_TRUE(queue.Push(static_cast<std::uint16_t>(i % 5), i, 1000 + i, bytes.data(), size));
    if (i % 3 == 2) {  // the consumer lags by up to three samples
      for (int k = 0; k < 3; ++k) {
        ASSERT_TRUE(queue.Pop(item, std::chrono::milliseconds(0)));
        const std::uint32_t n = i - 2 + static_cast<std::uint32_t>(k);
        EXPECT_EQ(item.sequence, n);
        EXPECT_EQ(item.channel, n % 5);
        EXPECT_EQ(item.publish_time_ns, 1000u + n);
        EXPECT_GT(item.log_time_ns, last_log_time);
        last_log_time = item.log_time_ns;
        ASSERT_EQ(item.data, Payload((n * 37) % 700, static_cast<std::uint8_t>(n)));
      }
    }
  }
  EXPECT_FALSE(queue.Pop(item, std::chrono::milliseconds(0)));
  EXPECT_EQ(queue.pushed(), 2100u);
  EXPECT_EQ(queue.dropped(), 0u);
}

TEST(SampleQueue, DropsAndCountsWhenFullWithoutBlocking) {
  SampleQueue queue(4096, &FakeClock);
  const auto bytes = Payload(200, 1);  // 232 bytes a record: 17 fit in 4096
  int accepted = 0;
  for (int i = 0; i < 40; ++i) accepted += queue.Push(0, 0, 0, bytes.data(), bytes.size()) ? 1 : 0;
  EXPECT_EQ(accepted, 4096 / 232);
  EXPECT_EQ(queue.dropped(), 40u - static_cast<std::uint64_t>(accepted));
  EXPECT_EQ(queue.peak_bytes(), static_cast<std::size_t>(accepted) * 232);
  // A sample larger than the ring never fits.
  const auto huge = Payload(5000, 2);
  SampleQueue::Item item;
  while (queue.Pop(item, std::chrono::milliseconds(0))) {
  }
  EXPECT_FALSE(queue.Push(0, 0, 0, huge.data(), huge.size()));
  EXPECT_TRUE(queue.Push(0, 0, 0, bytes.data(), bytes.size()));  // space is back
}

TEST(SampleQueue, StampsLogTimesInQueueOrderFromManyThreads) {
  SampleQueue queue(1 << 20, &FakeClock);
  constexpr int kThreads = 4, kEach = 5000;
  std::vector<std::thread> producers;
  for (int t = 0; t < kThreads; ++t) {
    producers.emplace_back([&queue, t] {
      const auto bytes = Payload(40, static_cast<std::uint8_t>(t));
      for (int i = 0; i < kEach; ++i) {
        while (!queue.Push(static_cast<std::uint16_t>(t), static_cast<std::uint32_t>(i), 0,
                           bytes.data(), bytes.size())) {
          std::this_thread::yield();
        }
      }
    });
  }
  SampleQueue::Item item;
  std::vector<std::uint32_t> next(kThreads, 0);
  std::uint64_t last = 0;
  int popped = 0;
  while (popped < kThreads * kEach) {
    if (!queue.Pop(item, std::chrono::milliseconds(1000))) break;
    ++popped;
    EXPECT_GT(item.log_time_ns, last);
    last = item.log_time_ns;
    EXPECT_EQ(item.sequence, next[item.channel]++) << "per producer order";
  }
  for (auto& producer : producers) producer.join();
  EXPECT_EQ(popped, kThreads * kEach);
}

TEST(SampleQueue, AllocatesNothingPerSample) {
  ASSERT_GT(testing::AllocationsOfAProbe(), 0u) << "the counter must see allocations";
  SampleQueue queue(1 << 16, &FakeClock);
  SampleQueue::Item item;
  item.data.reserve(1024);  // the consumer's buffer, grown once
  const auto bytes = Payload(300, 3);
  testing::AllocationCounter counter;
  for (int i = 0; i < 10000; ++i) {
    ASSERT_TRUE(queue.Push(1, static_cast<std::uint32_t>(i), 0, bytes.data(), bytes.size()));
    ASSERT_TRUE(queue.Pop(item, std::chrono::milliseconds(0)));
  }
  EXPECT_EQ(counter.count(), 0u);
}

TEST(SampleQueue, WakeEndsAWaitOnceEmpty) {
  SampleQueue queue(4096, &FakeClock);
  const auto bytes = Payload(10, 4);
  ASSERT_TRUE(queue.Push(0, 7, 0, bytes.data(), bytes.size()));
  std::thread waker([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    queue.Wake();
  });
  SampleQueue::Item item;
  ASSERT_TRUE(queue.Pop(item, std::chrono::seconds(10)));  // what is queued still comes out
  EXPECT_EQ(item.sequence, 7u);
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(queue.Pop(item, std::chrono::seconds(10)));
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
  waker.join();
}

TEST(SampleQueue, RefusesATinyRing) {
  EXPECT_THROW(SampleQueue(100, &FakeClock), std::invalid_argument);
}

// Debian 12's kernel (6.1) and later have MADV_POPULATE_WRITE; the queue's contents survive it.
TEST(SampleQueue, PrefaultKeepsWhatIsQueued) {
  SampleQueue queue(1 << 20, &FakeClock);
  const auto before = Payload(300, 3);
  ASSERT_TRUE(queue.Push(1, 7, 70, before.data(), before.size()));
  EXPECT_TRUE(queue.Prefault());
  const auto after = Payload(500, 9);
  ASSERT_TRUE(queue.Push(2, 8, 80, after.data(), after.size()));
  SampleQueue::Item item;
  ASSERT_TRUE(queue.Pop(item, std::chrono::milliseconds(0)));
  EXPECT_EQ(item.data, before);
  ASSERT_TRUE(queue.Pop(item, std::chrono::milliseconds(0)));
  EXPECT_EQ(item.data, after);
}

}  // namespace
}  // namespace tentacle::recording
