#include "tentacle/app/realtime.h"

#include <pthread.h>
#include <sched.h>

#include <cstring>

#include <spdlog/spdlog.h>

#include "tentacle/app/app.h"

namespace tentacle::app {

void AddRealtimeFlag(Flags& flags, int* priority) {
  flags.AddInt("rt-priority",
               "SCHED_FIFO priority 1..99 of the real-time loop (0: the default scheduler; needs "
               "CAP_SYS_NICE)",
               priority);
}

std::string CheckRealtimePriority(int priority) {
  if (priority < 0 || priority > 99) {
    return "--rt-priority: " + std::to_string(priority) + " is outside 0..99";
  }
  return {};
}

bool EnterRealtime(int priority, const std::string& loop) {
  if (priority == 0) return true;
  sched_param param{};
  param.sched_priority = priority;
  const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (error != 0) {
    spdlog::warn("{}: SCHED_FIFO priority {} refused ({}); running under the default scheduler",
                 loop, priority, std::strerror(error));
    return false;
  }
  spdlog::info("{}: SCHED_FIFO priority {}", loop, priority);
  return true;
}

}  // namespace tentacle::app
