// tentacle-bench-wakeup: how late a periodic thread wakes on this machine. A thread sleeps to
// absolute deadlines at a fixed rate (clock_nanosleep, CLOCK_MONOTONIC, TIMER_ABSTIME), as the
// simulated acquisition board and the bus loop of tentacle-actuation do, and records how long
// after each deadline it ran. The tail of that distribution is the floor under every QoS
// deadline of a stream published from such a loop: a topic deadline shorter than the machine's
// worst wake-up delay is missed by any implementation (docs/transport.md, "Deadlines").
// Optionally under SCHED_FIFO (--fifo-priority, needs CAP_SYS_NICE). Prints one JSON line.
#include <time.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <vector>

#include <nlohmann/json.hpp>

#include <spdlog/spdlog.h>

#include "tentacle/app/cli.h"
#include "tentacle/app/realtime.h"
#include "tentacle/app/stop_signal.h"

namespace {

std::int64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

double PercentileUs(const std::vector<std::int64_t>& sorted_ns, double q) {
  if (sorted_ns.empty()) return 0.0;
  const auto index = static_cast<std::size_t>(q * static_cast<double>(sorted_ns.size() - 1) + 0.5);
  return static_cast<double>(sorted_ns[std::min(index, sorted_ns.size() - 1)]) / 1000.0;
}

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::Cli app(
      "tentacle-bench-wakeup",
      "How late a periodic thread wakes on this machine (the floor under stream deadlines).");
  double rate_hz = 1000.0;
  double duration_s = 20.0;
  int fifo_priority = 0;
  app.flags().AddDouble("rate-hz", "wake-ups per second", &rate_hz);
  app.flags().AddDouble("duration-s", "how long to measure", &duration_s);
  app.flags().AddInt("fifo-priority", "SCHED_FIFO priority 1-99 (0: the default scheduler)",
                     &fifo_priority);
  if (auto code = app.Parse(argc, argv)) return *code;
  tentacle::app::WatchStopSignals();
  if (!(rate_hz > 0 && rate_hz <= 100'000) || !(duration_s > 0 && duration_s <= 3600)) {
    spdlog::error("--rate-hz must be in (0, 100000] and --duration-s in (0, 3600]");
    return 2;
  }
  if (fifo_priority < 0 || fifo_priority > 99) {
    spdlog::error("--fifo-priority must be 0-99, got {}", fifo_priority);
    return 2;
  }
  // A measurement under the default scheduler is no measurement of SCHED_FIFO: refused, stop.
  if (!tentacle::app::EnterRealtime(fifo_priority, "wake-up timer")) return 1;
  const auto period_ns = static_cast<std::int64_t>(1e9 / rate_hz);
  const auto count = static_cast<std::size_t>(duration_s * rate_hz);
  std::vector<std::int64_t> lateness_ns;
  lateness_ns.reserve(count);
  std::int64_t deadline_ns = MonotonicNs() + period_ns;
  for (std::size_t i = 0; i < count && !tentacle::app::StopRequested(); ++i) {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR &&
           !tentacle::app::StopRequested()) {
    }
    lateness_ns.push_back(MonotonicNs() - deadline_ns);
    deadline_ns += period_ns;
  }
  std::vector<std::int64_t> sorted = lateness_ns;
  std::sort(sorted.begin(), sorted.end());
  auto over = [&](double ms) {
    return std::count_if(sorted.begin(), sorted.end(),
                         [&](std::int64_t l) { return static_cast<double>(l) > ms * 1e6; });
  };
  nlohmann::json out{{"rate_hz", rate_hz},
                     {"wakeups", sorted.size()},
                     {"fifo_priority", fifo_priority},
                     {"p50_us", PercentileUs(sorted, 0.5)},
                     {"p99_us", PercentileUs(sorted, 0.99)},
                     {"p999_us", PercentileUs(sorted, 0.999)},
                     {"max_us", PercentileUs(sorted, 1.0)},
                     {"over_1ms", over(1)},
                     {"over_2ms", over(2)},
                     {"over_5ms", over(5)},
                     {"over_10ms", over(10)}};
  std::printf("%s\n", out.dump().c_str());
  return 0;
}
