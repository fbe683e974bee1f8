// How long the machine itself stalled while a test ran: one SCHED_FIFO 90 thread pinned to each
// online CPU (above every thread of the rig) sleeps 5 ms at a time and records how late it woke,
// and the hypervisor's steal time (/proc/stat) is read at the start and the end. A thread that
// is not pinned sees only the CPU it happens to run on: a vCPU held by the host, or by a
// non-preemptible kernel path, for 20 ms while the witness sat on the other one went unseen.
#pragma once

#include <atomic>
#include <cstdint>
#include <thread>
#include <vector>

namespace tentacle::testing {

class StallWitness {
 public:
  StallWitness();
  ~StallWitness();
  StallWitness(const StallWitness&) = delete;
  StallWitness& operator=(const StallWitness&) = delete;

  /// Stops the threads (once); the figures below stay.
  void Stop();
  /// The worst lateness of any CPU's witness, ms.
  double WorstMs() const;
  /// The worst lateness per CPU, ms.
  std::vector<double> WorstPerCpuMs() const;
  /// Steal time of all CPUs between the start and Stop() (or now), ms; 0 when not reported.
  double StealMs() const;

 private:
  std::atomic<bool> done_{false};
  std::vector<std::atomic<std::int64_t>> worst_ns_;
  std::vector<std::thread> threads_;
  std::int64_t steal_start_ticks_ = 0;
  std::int64_t steal_end_ticks_ = -1;
};

}  // namespace tentacle::testing
