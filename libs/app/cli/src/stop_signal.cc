// The one thread that turns SIGINT/SIGTERM into a stop request.
#include "tentacle/app/stop_signal.h"

#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <thread>

namespace tentacle::app {
namespace {

// Never destroyed: the detached signal thread may still use them while the program's static
// objects are destroyed at exit (ThreadSanitizer saw the condition variable destroyed after a
// notify of that thread's).
std::mutex& g_stop_mutex = *new std::mutex;
std::condition_variable& g_stop_cv = *new std::condition_variable;
std::atomic<bool> g_stop{false};
std::once_flag g_signal_once;

}  // namespace

void WatchStopSignals() {
  std::call_once(g_signal_once, [] {
    // Block SIGINT/SIGTERM in this thread (and every thread started after it); one thread waits
    // for them, so no handler runs in the middle of a DDS call.
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    std::thread([set] {
      int signal_number = 0;
      while (sigwait(&set, &signal_number) == 0) {
        if (signal_number == SIGINT || signal_number == SIGTERM) {
          {
            std::lock_guard<std::mutex> lock(g_stop_mutex);
            if (g_stop.exchange(true)) {
              // Second signal: the user insists.
              std::_Exit(128 + signal_number);
            }
          }
          g_stop_cv.notify_all();
        }
      }
    }).detach();
  });
}

bool StopRequested() { return g_stop.load(); }

bool WaitForStop(std::chrono::nanoseconds timeout) {
  std::unique_lock<std::mutex> lock(g_stop_mutex);
  return g_stop_cv.wait_for(lock, timeout, [] { return g_stop.load(); });
}

void RequestStop() {
  {
    std::lock_guard<std::mutex> lock(g_stop_mutex);
    g_stop = true;
  }
  g_stop_cv.notify_all();
}

}  // namespace tentacle::app
