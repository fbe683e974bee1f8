// Real-time scheduling of a service's hot loop: the bus cycle of tentacle-actuation, the serial
// reader of tentacle-sensing, the simulated devices' serving loops (docs/hardware.md, "Real-time
// priority").
#pragma once

#include <string>

namespace tentacle::app {

class Flags;

/// Adds --rt-priority (SCHED_FIFO priority 1..99 of the program's real-time loop; 0, the default,
/// leaves it under the default scheduler) to `flags`, stored in `priority`.
void AddRealtimeFlag(Flags& flags, int* priority);

/// "" when `priority` is a valid --rt-priority, else the error naming the flag.
std::string CheckRealtimePriority(int priority);

/// Puts the calling thread (only it, and the threads it starts afterwards) under SCHED_FIFO at
/// `priority`; 0 does nothing. `loop` names the loop in the log. When the system refuses (no
/// CAP_SYS_NICE, no real-time budget in a container) a warning says why and the loop runs on
/// under the default scheduler: returns false.
bool EnterRealtime(int priority, const std::string& loop);

}  // namespace tentacle::app
