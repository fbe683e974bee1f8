// The hand-over between the DDS threads that receive samples and the recorder's writer thread:
// a bounded FIFO of serialized samples in one byte ring allocated up front. Push copies a sample
// in and never allocates or waits for the disk; when the ring is full the sample is dropped and
// counted, so a slow disk costs samples of the recording, never a stalled reader. No DDS, no
// file: unit-tested alone (sample_queue_test.cc).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

namespace tentacle::recording {

class SampleQueue {
 public:
  /// Nanoseconds now (the recording's log time; CLOCK_REALTIME in the recorder).
  using Clock = std::uint64_t (*)();

  struct Item {
    std::uint16_t channel = 0;
    std::uint32_t sequence = 0;
    std::uint64_t log_time_ns = 0;
    std::uint64_t publish_time_ns = 0;
    std::vector<std::uint8_t> data;  ///< reused from one Pop to the next
  };

  /// A ring of `capacity_bytes` (each sample takes its size plus a 32-byte record, rounded up to
  /// 8); throws std::invalid_argument below 4 KiB.
  SampleQueue(std::size_t capacity_bytes, Clock clock);

  /// Copies the sample in and stamps it with the clock, under the queue's lock, so log times
  /// ascend in queue order whatever thread pushed. Thread-safe, allocation-free. False when it
  /// did not fit (dropped, counted).
  bool Push(std::uint16_t channel, std::uint32_t sequence, std::uint64_t publish_time_ns,
            const std::uint8_t* data, std::size_t size);

  /// Takes the oldest sample into `item`. When the queue is empty, waits up to `timeout` (or
  /// until an eighth of the ring is full, or Wake()), so the consumer wakes to write batches, not
  /// once per sample (a wake-up per sample cost more CPU than the recording itself); false when
  /// it is still empty. One consumer thread.
  bool Pop(Item& item, std::chrono::milliseconds timeout);

  /// Ends the current and every later wait of Pop once the queue is empty (closing).
  void Wake();

  std::uint64_t pushed() const;
  std::uint64_t dropped() const;
  /// The most bytes the ring ever held (how close a slow disk came to dropping).
  std::size_t peak_bytes() const;
  std::size_t capacity_bytes() const { return capacity_; }

  /// Has the kernel back every page of the ring now, without touching its contents
  /// (madvise MADV_POPULATE_WRITE, Linux 5.14), so that the receiving threads never take a page
  /// fault on it: on the reference VM those were a twentieth of the recorder's cost while the
  /// ring first filled. Safe beside Push; run by the recorder's writer thread at start. False
  /// when the kernel cannot (the pages then come as the ring fills).
  bool Prefault() noexcept;

 private:
  struct Record;
  void Read(std::size_t pos, void* out, std::size_t size) const;
  void WriteAt(std::size_t pos, const void* in, std::size_t size);

  const std::size_t capacity_;
  const Clock clock_;
  struct FreeRing {
    void operator()(std::uint8_t* ring) const noexcept;
  };
  std::unique_ptr<std::uint8_t, FreeRing> ring_;  // page-aligned (Prefault)
  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::size_t head_ = 0;  // next record to read
  std::size_t tail_ = 0;  // where the next record goes
  std::size_t used_ = 0;  // bytes between head_ and tail_, skipped ends included
  std::size_t peak_ = 0;
  std::uint64_t pushed_ = 0;
  std::uint64_t dropped_ = 0;
  bool waiting_ = false;
  bool woken_ = false;
};

}  // namespace tentacle::recording
