// The kernel threads on a serial device's receive path, raised above ordinary load while a rig
// runs (docs/realtime.md, "Kernel workers"). Every byte a tty receives — from a USB-serial
// adapter or a pseudo-terminal alike — reaches its reader through flush_to_ldisc, which runs in
// an unbound workqueue thread (kworker/uN:M) under the default scheduler: with two busy
// processes on two cores, measured waits of 6-10 ms there made servo replies miss their 5 ms
// timeout although every Tentacle thread ran under SCHED_FIFO. The boost puts those threads at
// a low SCHED_FIFO priority (below every Tentacle thread), watches for new ones the kernel
// starts, and puts every thread it changed back under the default scheduler when it ends —
// also those it finds at its own priority, which a launcher killed with SIGKILL left raised.
#pragma once

#include <atomic>
#include <condition_variable>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <thread>

namespace tentacle::launch {

class KernelWorkerBoost {
 public:
  /// Starts watching `proc_root` ("/proc" except in tests) for threads whose name starts with
  /// "kworker/u" and raises them to SCHED_FIFO `priority`, rescanning every `rescan_ms`.
  KernelWorkerBoost(int priority, std::string proc_root = "/proc", int rescan_ms = 20);
  ~KernelWorkerBoost();  ///< restores the default scheduler on every thread it raised
  KernelWorkerBoost(const KernelWorkerBoost&) = delete;
  KernelWorkerBoost& operator=(const KernelWorkerBoost&) = delete;

  /// Threads raised so far (still alive or not).
  int raised() const { return raised_.load(); }
  /// Why raising failed (the first refusal), "" when none did.
  std::string problem() const;

  /// One scan now (the thread does the same every rescan_ms).
  void Scan();

 private:
  int priority_;
  std::string proc_root_;
  int rescan_ms_;
  mutable std::mutex mutex_;
  std::condition_variable stop_cv_;
  bool stop_ = false;
  std::map<int, std::string> changed_;  // tid -> name
  std::mutex scan_mutex_;               // one Scan at a time
  std::set<int> seen_;                  // processes already looked at
  std::string problem_;
  std::atomic<int> raised_{0};
  std::thread thread_;
};

}  // namespace tentacle::launch
