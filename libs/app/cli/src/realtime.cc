#include "tentacle/app/realtime.h"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <string>

#include <spdlog/spdlog.h>

#include "tentacle/app/flags.h"
#include "tentacle/serial/latency_timer.h"

namespace tentacle::app {
namespace {

constexpr int kCapIpcLock = 14;  // linux/capability.h

// Whether the process holds `capability` in its effective set (from /proc, so no libcap).
bool HasCapability(int capability) {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("CapEff:", 0) != 0) continue;
    const unsigned long long mask = std::strtoull(line.c_str() + 7, nullptr, 16);
    return ((mask >> capability) & 1ULL) != 0;
  }
  return false;
}

std::string Why(int error) {
  if (error == EPERM) {
    return std::string(std::strerror(error)) +
           ": needs root, CAP_SYS_NICE or an RLIMIT_RTPRIO (systemd LimitRTPRIO=, "
           "/etc/security/limits.conf rtprio) at least this high";
  }
  return std::strerror(error);
}

bool SetFifo(int priority, int* error) {
  sched_param param{};
  param.sched_priority = priority;
  *error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  return *error == 0;
}

}  // namespace

void AddRealtimeFlag(Flags& flags, int* priority) {
  flags.AddInt("rt-priority",
               "SCHED_FIFO priority 1..99 of the real-time loop, other threads " +
                   std::to_string(kTransportBelowLoop) +
                   " below (0: the default scheduler; also $TENTACLE_REALTIME=off)",
               priority);
}

std::string CheckRealtimePriority(int priority) {
  if (priority < 0 || priority > 99) {
    return "--rt-priority: " + std::to_string(priority) + " is outside 0..99";
  }
  return {};
}

bool RealtimeDisabledByEnvironment() {
  const char* value = std::getenv("TENTACLE_REALTIME");
  if (value == nullptr) return false;
  const std::string v = value;
  return v == "off" || v == "0" || v == "false" || v == "no";
}

RealtimeResult EnterProcessRealtime(int priority, const std::string& program) {
  RealtimeResult result;
  if (priority <= 0 || RealtimeDisabledByEnvironment()) return result;
  // Locking with MCL_FUTURE under a finite RLIMIT_MEMLOCK makes any mapping past the limit fail
  // (Fast DDS's shared-memory segments, thread stacks), so only without a limit.
  rlimit limit{};
  const bool unlimited = getrlimit(RLIMIT_MEMLOCK, &limit) == 0 && limit.rlim_cur == RLIM_INFINITY;
  std::string lock_problem;
  if (unlimited || HasCapability(kCapIpcLock)) {
    // MCL_ONFAULT: lock pages as they are touched instead of faulting in every thread's whole
    // stack reservation up front (8 MiB each, dozens of threads).
    if (mlockall(MCL_CURRENT | MCL_FUTURE | MCL_ONFAULT) == 0) {
      result.locked = true;
    } else {
      lock_problem = std::string("mlockall: ") + std::strerror(errno);
    }
  } else {
    lock_problem = "memory not locked (needs CAP_IPC_LOCK or LimitMEMLOCK=infinity)";
  }
  int error = 0;
  result.scheduled = SetFifo(priority, &error);
  if (!result.scheduled) {
    result.reason = "SCHED_FIFO priority " + std::to_string(priority) + " refused (" + Why(error) +
                    ")" + (lock_problem.empty() ? "" : "; " + lock_problem);
    spdlog::warn("{}: {}; running under the default scheduler (docs/realtime.md)", program,
                 result.reason);
    return result;
  }
  if (!lock_problem.empty()) {
    result.reason = lock_problem;
    spdlog::warn("{}: {}; pages of the loop may be swapped out (docs/realtime.md)", program,
                 lock_problem);
  }
  spdlog::info("real time: threads at SCHED_FIFO {}{}", priority,
               result.locked ? ", memory locked" : "");
  return result;
}

bool EnterRealtime(int priority, const std::string& loop) {
  if (priority <= 0 || RealtimeDisabledByEnvironment()) return true;
  int error = 0;
  if (!SetFifo(priority, &error)) {
    spdlog::warn("{}: SCHED_FIFO priority {} refused ({}); running under the default scheduler",
                 loop, priority, Why(error));
    return false;
  }
  spdlog::info("{}: SCHED_FIFO priority {}", loop, priority);
  return true;
}

void LowerSerialLatency(const std::string& device) {
  const serial::LatencyTimer timer = serial::LowerLatencyTimer(device);
  if (!timer.present) return;
  static std::mutex mutex;
  static std::set<std::string> reported;
  std::lock_guard<std::mutex> lock(mutex);
  if (!reported.insert(device + "=" + std::to_string(timer.after_ms)).second) return;
  if (!timer.problem.empty()) {
    spdlog::warn("{}: USB-serial latency timer: {}", device, timer.problem);
  } else if (timer.after_ms != timer.before_ms) {
    spdlog::info("{}: USB-serial latency timer lowered from {} to {} ms", device, timer.before_ms,
                 timer.after_ms);
  } else {
    spdlog::info("{}: USB-serial latency timer {} ms", device, timer.after_ms);
  }
}

}  // namespace tentacle::app
