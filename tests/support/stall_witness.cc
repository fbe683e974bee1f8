// StallWitness (stall_witness.h).
#include "stall_witness.h"

#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <sstream>
#include <string>

namespace tentacle::testing {

namespace {

// The "cpu" line of /proc/stat: user nice system idle iowait irq softirq steal ...
std::int64_t StealTicks() {
  std::ifstream in("/proc/stat");
  std::string line;
  if (!std::getline(in, line) || line.rfind("cpu ", 0) != 0) return 0;
  std::istringstream fields(line.substr(4));
  std::int64_t value = 0;
  for (int i = 0; i < 8 && (fields >> value); ++i) {
  }
  return fields ? value : 0;
}

}  // namespace

StallWitness::StallWitness()
    : worst_ns_(static_cast<std::size_t>(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN)))),
      steal_start_ticks_(StealTicks()) {
  for (std::size_t cpu = 0; cpu < worst_ns_.size(); ++cpu) {
    worst_ns_[cpu] = 0;
    threads_.emplace_back([this, cpu] {
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(cpu, &set);
      pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
      sched_param param{};
      param.sched_priority = 90;
      pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
      auto next = std::chrono::steady_clock::now();
      while (!done_) {
        next += std::chrono::milliseconds(5);
        std::this_thread::sleep_until(next);
        const auto late = std::chrono::duration_cast<std::chrono::nanoseconds>(
                              std::chrono::steady_clock::now() - next)
                              .count();
        if (late > worst_ns_[cpu]) worst_ns_[cpu] = late;
        next = std::max(next, std::chrono::steady_clock::now());
      }
    });
  }
}

StallWitness::~StallWitness() { Stop(); }

void StallWitness::Stop() {
  if (done_.exchange(true)) return;
  for (auto& thread : threads_) thread.join();
  steal_end_ticks_ = StealTicks();
}

double StallWitness::WorstMs() const {
  const auto per_cpu = WorstPerCpuMs();
  return per_cpu.empty() ? 0.0 : *std::max_element(per_cpu.begin(), per_cpu.end());
}

std::vector<double> StallWitness::WorstPerCpuMs() const {
  std::vector<double> ms;
  for (const auto& worst : worst_ns_) ms.push_back(static_cast<double>(worst.load()) / 1e6);
  return ms;
}

double StallWitness::StealMs() const {
  const std::int64_t end = steal_end_ticks_ >= 0 ? steal_end_ticks_ : StealTicks();
  return static_cast<double>(end - steal_start_ticks_) * 1000.0 /
         static_cast<double>(sysconf(_SC_CLK_TCK));
}

}  // namespace tentacle::testing
