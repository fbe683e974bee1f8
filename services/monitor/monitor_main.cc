// tentacle-monitor: the live view of a domain's health. Subscribes to tentacle/health, keeps the
// latest report of every process, declares a process gone when its health writer loses
// liveliness (within the 500 ms health lease, not the 20 s participant lease), and shows a table
// refreshed every second, or JSON for scripts (--json: one snapshot per line; --once: one and
// exit).
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <mutex>

#include <spdlog/spdlog.h>

#include "tentacle/app/app.h"
#include "tentacle/monitor/health_board.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/health_translate.h"
#include "tentacle/transport/writer.h"

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-monitor",
                         "Shows rate, latency, deadline misses, losses and liveliness of every "
                         "process and topic on a domain.");
  bool once = false;
  bool json = false;
  int interval_ms = 1000;
  double wait_s = 2.0;
  double duration_s = 0.0;
  app.flags().AddBool("once", "print one snapshot and exit", &once);
  app.flags().AddBool("json", "JSON instead of the table (one object per line)", &json);
  app.flags().AddInt("interval-ms", "refresh period, ms", &interval_ms);
  app.flags().AddDouble("wait", "with --once: seconds to collect reports before printing", &wait_s);
  app.flags().AddDouble("duration", "stop after this many seconds (0: until stopped)",
                        &duration_s);
  if (auto code = app.Parse(argc, argv)) return *code;
  if (interval_ms < 10) {
    spdlog::error("--interval-ms {} is below 10", interval_ms);
    return 2;
  }

  try {
    tentacle::transport::NodeOptions options = app.NodeOptions();
    options.publish_health = false;  // the monitor watches; it does not clutter its own table
    tentacle::transport::Node node(options);
    std::mutex mutex;
    tentacle::monitor::HealthBoard board;
    tentacle::transport::EndpointOptions quiet;
    quiet.report_health = false;
    auto reader = node.CreateReader<tentacle::msg::Health>(
        tentacle::transport::topic::kHealth,
        [&](const tentacle::msg::Health& health, const tentacle::transport::ReceiveInfo& info) {
          auto report = tentacle::transport::FromHealthMsg(health);
          std::lock_guard<std::mutex> lock(mutex);
          board.OnReport(std::move(report), info.publication_id, tentacle::transport::MonotonicNs());
        },
        quiet);
    reader->OnLiveliness([&](std::uint64_t publication, bool alive) {
      std::lock_guard<std::mutex> lock(mutex);
      board.OnLiveliness(publication, alive, tentacle::transport::MonotonicNs());
    });

    const bool tty = isatty(STDOUT_FILENO) == 1;
    auto render = [&] {
      const std::int64_t now = tentacle::transport::MonotonicNs();
      std::lock_guard<std::mutex> lock(mutex);
      board.Tick(now);
      if (json) {
        auto snapshot = board.ToJson(node.domain_id(), now);
        snapshot["time_ns"] = tentacle::transport::RealtimeNs();
        std::cout << snapshot.dump() << std::endl;
      } else {
        if (tty && !once) std::cout << "\x1b[H\x1b[2J";
        std::cout << board.ToTable(node.domain_id(), now) << std::endl;
      }
    };

    if (once) {
      app.WaitFor(std::chrono::milliseconds(static_cast<std::int64_t>(wait_s * 1000)));
      render();
      return 0;
    }
    const auto start = std::chrono::steady_clock::now();
    auto next = start;
    while (!app.StopRequested()) {
      next += std::chrono::milliseconds(interval_ms);
      if (app.WaitFor(next - std::chrono::steady_clock::now())) break;
      render();
      if (duration_s > 0 &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >=
              duration_s) {
        break;
      }
    }
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return 1;
  }
  return 0;
}
