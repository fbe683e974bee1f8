// The byte ring of SampleQueue. A record is a fixed 32-byte header and the payload, padded to 8;
// a record never wraps: when the end of the ring is too short for it, the rest of the ring is
// skipped (marked, or implicit when shorter than a header) and it goes to the start.
#include "tentacle/recording/sample_queue.h"

#include <sys/mman.h>

#include <cstdlib>
#include <cstring>
#include <new>
#include <stdexcept>

namespace tentacle::recording {

struct SampleQueue::Record {
  std::uint32_t size = 0;  // payload bytes
  std::uint16_t channel = 0;
  std::uint16_t skip = 0;  // 1: the rest of the ring is unused, go to the start
  std::uint32_t sequence = 0;
  std::uint32_t reserved = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
};

namespace {
constexpr std::size_t kRecordBytes = 32;
static_assert(sizeof(std::uint64_t) * 4 == kRecordBytes);
constexpr std::size_t Padded(std::size_t bytes) { return (bytes + 7) & ~std::size_t{7}; }
constexpr std::size_t kPage = 4096;
}  // namespace

SampleQueue::SampleQueue(std::size_t capacity_bytes, Clock clock)
    : capacity_(Padded(capacity_bytes)), clock_(clock) {
  static_assert(sizeof(Record) == kRecordBytes);
  if (capacity_bytes < 4096) {
    throw std::invalid_argument("queue of " + std::to_string(capacity_bytes) +
                                " bytes: at least 4096 are needed");
  }
  if (clock_ == nullptr) throw std::invalid_argument("queue without a clock");
  // Not zeroed: its pages are touched as the ring first fills or by Prefault, not all at once
  // at start. Page-aligned, rounded up to whole pages, for madvise.
  const std::size_t bytes = (capacity_ + kPage - 1) / kPage * kPage;
  ring_.reset(static_cast<std::uint8_t*>(std::aligned_alloc(kPage, bytes)));
  if (!ring_) throw std::bad_alloc();
}

void SampleQueue::FreeRing::operator()(std::uint8_t* ring) const noexcept { std::free(ring); }

bool SampleQueue::Prefault() noexcept {
#ifdef MADV_POPULATE_WRITE
  const std::size_t bytes = (capacity_ + kPage - 1) / kPage * kPage;
  return madvise(ring_.get(), bytes, MADV_POPULATE_WRITE) == 0;
#else
  return false;
#endif
}

void SampleQueue::Read(std::size_t pos, void* out, std::size_t size) const {
  std::memcpy(out, ring_.get() + pos, size);
}

void SampleQueue::WriteAt(std::size_t pos, const void* in, std::size_t size) {
  if (size > 0) std::memcpy(ring_.get() + pos, in, size);
}

bool SampleQueue::Push(std::uint16_t channel, std::uint32_t sequence, std::uint64_t publish_time_ns,
                       const std::uint8_t* data, std::size_t size) {
  const std::size_t need = Padded(kRecordBytes + size);
  std::unique_lock<std::mutex> lock(mutex_);
  std::size_t pos = tail_;
  std::size_t skip = 0;
  if (capacity_ - pos < need) {
    skip = capacity_ - pos;
    pos = 0;
  }
  if (need > capacity_ || used_ + skip + need > capacity_) {
    ++dropped_;
    return false;
  }
  if (skip >= kRecordBytes) {
    Record marker;
    marker.skip = 1;
    WriteAt(tail_, &marker, kRecordBytes);
  }
  Record record;
  record.size = static_cast<std::uint32_t>(size);
  record.channel = channel;
  record.sequence = sequence;
  record.log_time_ns = clock_();
  record.publish_time_ns = publish_time_ns;
  WriteAt(pos, &record, kRecordBytes);
  WriteAt(pos + kRecordBytes, data, size);
  tail_ = pos + need == capacity_ ? 0 : pos + need;
  used_ += skip + need;
  if (used_ > peak_) peak_ = used_;
  ++pushed_;
  const bool wake = waiting_ && used_ >= capacity_ / 8;
  lock.unlock();
  if (wake) ready_.notify_one();
  return true;
}

bool SampleQueue::Pop(Item& item, std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (used_ == 0) {
    if (woken_) return false;
    waiting_ = true;
    ready_.wait_for(lock, timeout, [&] { return used_ >= capacity_ / 8 || woken_; });
    waiting_ = false;
    if (used_ == 0) return false;
  }
  // Skip the unused end of the ring, if the next record is at the start.
  const std::size_t rest = capacity_ - head_;
  Record record;
  if (rest >= kRecordBytes) Read(head_, &record, kRecordBytes);
  if (rest < kRecordBytes || record.skip != 0) {
    used_ -= rest;
    head_ = 0;
    Read(head_, &record, kRecordBytes);
  }
  item.channel = record.channel;
  item.sequence = record.sequence;
  item.log_time_ns = record.log_time_ns;
  item.publish_time_ns = record.publish_time_ns;
  const std::uint8_t* payload = ring_.get() + head_ + kRecordBytes;
  item.data.assign(payload, payload + record.size);  // reuses the item's buffer
  const std::size_t need = Padded(kRecordBytes + record.size);
  head_ = head_ + need == capacity_ ? 0 : head_ + need;
  used_ -= need;
  return true;
}

void SampleQueue::Wake() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    woken_ = true;
  }
  ready_.notify_all();
}

std::uint64_t SampleQueue::pushed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return pushed_;
}

std::uint64_t SampleQueue::dropped() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

std::size_t SampleQueue::peak_bytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return peak_;
}

}  // namespace tentacle::recording
