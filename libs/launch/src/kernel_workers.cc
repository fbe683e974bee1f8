#include "tentacle/launch/kernel_workers.h"

#include <sched.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>

namespace tentacle::launch {

KernelWorkerBoost::KernelWorkerBoost(int priority, std::string proc_root, int rescan_ms)
    : priority_(priority), proc_root_(std::move(proc_root)), rescan_ms_(rescan_ms) {
  Scan();
  thread_ = std::thread([this] {
    std::unique_lock<std::mutex> lock(mutex_);
    while (
        !stop_cv_.wait_for(lock, std::chrono::milliseconds(rescan_ms_), [this] { return stop_; })) {
      lock.unlock();
      Scan();
      lock.lock();
    }
  });
}

KernelWorkerBoost::~KernelWorkerBoost() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  stop_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  sched_param normal{};
  for (const auto& [tid, name] : changed_) {
    // Only if it is still the thread we raised: a tid may have been reused since.
    std::ifstream comm(proc_root_ + "/" + std::to_string(tid) + "/comm");
    std::string now;
    if (std::getline(comm, now) && now == name) sched_setscheduler(tid, SCHED_OTHER, &normal);
  }
}

std::string KernelWorkerBoost::problem() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return problem_;
}

void KernelWorkerBoost::Scan() {
  namespace fs = std::filesystem;
  // Only processes not seen before are looked at (a listing of /proc is cheap, reading every
  // comm is not), so the scan can run often enough to catch a worker the kernel just started.
  std::lock_guard<std::mutex> scanning(scan_mutex_);
  std::set<int> present;
  std::error_code error;
  for (const auto& entry : fs::directory_iterator(proc_root_, error)) {
    const std::string pid = entry.path().filename().string();
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    const int tid = std::stoi(pid);
    present.insert(tid);
    if (seen_.count(tid) != 0) continue;
    std::ifstream comm(entry.path() / "comm");
    std::string name;
    if (!std::getline(comm, name)) continue;
    seen_.insert(tid);
    if (name.rfind("kworker/u", 0) != 0) continue;
    const int policy = sched_getscheduler(tid);
    sched_param param{};
    if (policy == SCHED_FIFO && sched_getparam(tid, &param) == 0 &&
        param.sched_priority == priority_) {
      // At exactly our priority: left so by a boost that could not put it back (a launcher
      // killed with SIGKILL), or by one running beside us: ours to put back at the end too.
      std::lock_guard<std::mutex> lock(mutex_);
      changed_.emplace(tid, name);
      continue;
    }
    if (policy != SCHED_OTHER) continue;  // someone else's choice
    param.sched_priority = priority_;
    std::lock_guard<std::mutex> lock(mutex_);
    if (sched_setscheduler(tid, SCHED_FIFO, &param) == 0) {
      changed_[tid] = name;
      ++raised_;
    } else if (problem_.empty()) {
      problem_ = "cannot raise " + name + " (" + std::strerror(errno) + ")";
    }
  }
  // Forget what exited, so a reused pid is looked at again.
  for (auto it = seen_.begin(); it != seen_.end();) {
    it = present.count(*it) == 0 ? seen_.erase(it) : std::next(it);
  }
}

}  // namespace tentacle::launch
