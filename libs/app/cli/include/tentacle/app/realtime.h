// Real-time scheduling of a Tentacle process (docs/realtime.md): which threads run under
// SCHED_FIFO, at which priority, and what happens where the system does not allow it.
//
// A service's hot loop (actuation's bus cycle, sensing's board reader and EMG chain, the
// simulated devices' clocks) runs at its --rt-priority; every other thread of the process —
// above all Fast DDS's receive and event threads, which carry the loop's topics and run
// control's activation path and detection's slope in their listeners — runs kTransportBelowLoop
// below it. Threads inherit the policy of the thread that creates them, so the process enters
// real time before it creates its DomainParticipant. Where the process may not (no root, no
// CAP_SYS_NICE, RLIMIT_RTPRIO 0, no real-time budget), one warning says why and everything runs
// on under the default scheduler. TENTACLE_REALTIME=off (what tentacle-launch sets for a manifest
// or service with `realtime: false`) or --rt-priority 0 turns it off.
#pragma once

#include <string>

namespace tentacle::app {

class Flags;

/// Other threads of a process run this far below its hot loop.
inline constexpr int kTransportBelowLoop = 5;

/// Adds --rt-priority (SCHED_FIFO priority 1..99 of the program's real-time loop; 0 leaves the
/// process under the default scheduler) to `flags`; `*priority` holds the program's default.
void AddRealtimeFlag(Flags& flags, int* priority);

/// "" when `priority` is a valid --rt-priority, else the error naming the flag.
std::string CheckRealtimePriority(int priority);

/// True when the environment turns real time off (TENTACLE_REALTIME=off, 0, false or no).
bool RealtimeDisabledByEnvironment();

/// What the process got, for the log and the tests.
struct RealtimeResult {
  bool scheduled = false;  ///< the calling thread is under SCHED_FIFO
  bool locked = false;     ///< mlockall() took effect
  std::string reason;      ///< why not, when either is false and was wanted
};

/// Process set-up, called by the main thread before it starts any other thread: locks the
/// process's memory (mlockall of what is and will be mapped, locked as it is touched, so a
/// page is never swapped out under the loop; only where the lock is allowed without a limit,
/// since a limit would make later allocations fail) and puts the calling thread — and through
/// inheritance every thread it then creates — under SCHED_FIFO at `priority`. 0 or the
/// environment switch does nothing. `program` names the process in the one warning.
RealtimeResult EnterProcessRealtime(int priority, const std::string& program);

/// Puts the calling thread (only it, and the threads it starts afterwards) under SCHED_FIFO at
/// `priority`; 0 or the environment switch does nothing (true). `loop` names the loop in the
/// log. When the system refuses, a warning says why and the loop runs on under the default
/// scheduler: returns false.
bool EnterRealtime(int priority, const std::string& loop);

/// Before a service opens `device`: lowers a USB-serial adapter's latency timer to 1 ms
/// (serial::LowerLatencyTimer), logging what it did, or a warning that says how to, once per
/// device and value.
void LowerSerialLatency(const std::string& device);

}  // namespace tentacle::app
