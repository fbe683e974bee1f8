// SIGINT/SIGTERM as a stop request the program polls or waits on. One thread takes the signals
// (they are blocked in every thread started after WatchStopSignals()), so no handler ever runs
// in the middle of a library call; a second signal ends the process at once (the user insists).
// Programs that wait in ppoll/clock_nanosleep on their own (the simulators) use their own
// signalfd or handler instead and do not call WatchStopSignals().
#pragma once

#include <chrono>

namespace tentacle::app {

/// Starts the signal thread (once per process). Call from the main thread before it starts any
/// other thread, so that every later thread inherits the blocked signals.
void WatchStopSignals();

/// A stop was requested (a signal, or RequestStop()).
bool StopRequested();

/// Sleeps up to `timeout`, returning early (true) when a stop was requested.
bool WaitForStop(std::chrono::nanoseconds timeout);

/// Requests the stop as if SIGTERM arrived.
void RequestStop();

}  // namespace tentacle::app
