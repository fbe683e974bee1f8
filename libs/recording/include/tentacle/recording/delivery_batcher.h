// Coalesces the wake-ups of a DDS receive thread. A reader that takes every sample as it arrives
// has its receive thread woken once per sample; on the reference VM (a PVM guest, where a
// context switch goes through the hypervisor) those wake-ups, not the recording, were most of
// the recorder's cost. Called after each delivery on the receiving thread, the batcher puts the
// thread to sleep until the next tick of its period when the thread had waited for that
// delivery (its queue was empty), so the samples of a period gather meanwhile in the transport's
// queue and are taken in one go on the next tick. Deliveries taken without a wait in between are
// a backlog and go on at once. Whether the thread waited is what the kernel says: its count of
// voluntary context switches (getrusage RUSAGE_THREAD) rose since the last delivery. A thread
// only preempted by a busy machine did not wait (its queue is not empty), and sleeping then
// would only let the queue grow. The kernel is asked only when the time between two deliveries
// leaves room for a wait (kMinWaitNs): inside a backlog, deliveries follow each other closer than
// a wait and a wake-up can, and the system call per sample was a tenth of the recorder's cost. The
// thread's wake-ups fall from one per sample to about two per period; the price is up to a period
// of delay and a transport queue that holds a period of samples (docs/recording.md, "Recorder").
#pragma once

#include <chrono>
#include <cstdint>

namespace tentacle::recording {

class DeliveryBatcher {
 public:
  /// `period` > 0: the tick.
  explicit DeliveryBatcher(std::chrono::nanoseconds period);
  /// The calling thread's own batcher (one per receiving thread), made with `period` on the
  /// thread's first call; later calls on that thread get it whatever their period.
  static DeliveryBatcher& ForThisThread(std::chrono::nanoseconds period);

  /// For a delivery that ended at `now_ns` (monotonic), `waited` whether the thread had waited
  /// for it: the time to sleep until (same clock), or 0 to go on at once. One thread per batcher.
  std::int64_t SleepUntil(bool waited, std::int64_t now_ns);

  /// Called at the end of each delivery on the receiving thread, `start_ns` when it began
  /// (CLOCK_MONOTONIC): finds out whether the thread waited for it and sleeps as SleepUntil says.
  void AfterDelivery(std::int64_t start_ns);

  /// Deliveries closer than this (us apart, Fast DDS's own processing of the sample included)
  /// are taken for a backlog without asking the kernel. A wait for the next sample lasts a
  /// sample period (200 us on average at the rig's rate), and a wait missed because it was
  /// shorter costs only a wake-up, never a sample.
  static constexpr std::int64_t kMinWaitNs = 50'000;

  std::uint64_t sleeps() const { return sleeps_; }

 private:
  const std::int64_t period_ns_;
  std::int64_t tick_ns_ = 0;              // the last tick slept until (0: none yet)
  std::int64_t voluntary_switches_ = -1;  // the thread's count when last asked (-1: never)
  std::int64_t last_end_ns_ = 0;          // when the last delivery (or sleep) ended
  std::uint64_t sleeps_ = 0;
};

}  // namespace tentacle::recording
