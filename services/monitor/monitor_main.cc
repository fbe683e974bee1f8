// tentacle-monitor: the live view of a domain's health. Subscribes to tentacle/health, keeps the
// latest report of every process, declares a process gone when its health writer loses
// liveliness (within the 500 ms health lease, not the 20 s participant lease), and shows a table
// refreshed every second, or JSON for scripts (--json: one snapshot per line; --once: one and
// exit).
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <mutex>
#include <string>

#include <spdlog/spdlog.h>

#include "tentacle/app/service.h"
#include "tentacle/monitor/health_board.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/health_translate.h"
#include "tentacle/transport/writer.h"

namespace {

namespace transport = tentacle::transport;

struct MonitorOptions {
  bool once = false;
  bool json = false;
  int interval_ms = 1000;
  double wait_s = 2.0;
  double duration_s = 0.0;
};

class Monitor {
 public:
  Monitor(tentacle::app::App& app, transport::Node& node, const MonitorOptions& options)
      : app_(app), node_(node), options_(options) {
    transport::EndpointOptions quiet;
    quiet.report_health = false;
    reader_ = node.CreateReader<tentacle::msg::Health>(
        transport::topic::kHealth,
        [this](const tentacle::msg::Health& health, const transport::ReceiveInfo& info) {
          auto report = transport::FromHealthMsg(health);
          std::lock_guard<std::mutex> lock(mutex_);
          board_.OnReport(std::move(report), info.publication_id, transport::MonotonicNs());
        },
        quiet);
    reader_->OnLiveliness([this](std::uint64_t publication, bool alive) {
      std::lock_guard<std::mutex> lock(mutex_);
      board_.OnLiveliness(publication, alive, transport::MonotonicNs());
    });
  }

  void Run() {
    const MonitorOptions& o = options_;
    if (o.once) {
      app_.WaitFor(std::chrono::milliseconds(static_cast<std::int64_t>(o.wait_s * 1000)));
      Render();
      return;
    }
    const auto start = std::chrono::steady_clock::now();
    auto next = start;
    while (!app_.StopRequested()) {
      next += std::chrono::milliseconds(o.interval_ms);
      if (app_.WaitFor(next - std::chrono::steady_clock::now())) break;
      Render();
      if (o.duration_s > 0 &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >=
              o.duration_s) {
        break;
      }
    }
  }

 private:
  void Render() {
    const std::int64_t now = transport::MonotonicNs();
    std::lock_guard<std::mutex> lock(mutex_);
    board_.Tick(now);
    if (options_.json) {
      auto snapshot = board_.ToJson(node_.domain_id(), now);
      snapshot["time_ns"] = transport::RealtimeNs();
      std::cout << snapshot.dump() << std::endl;
    } else {
      if (tty_ && !options_.once) std::cout << "\x1b[H\x1b[2J";
      std::cout << board_.ToTable(node_.domain_id(), now) << std::endl;
    }
  }

  tentacle::app::App& app_;
  transport::Node& node_;
  const MonitorOptions options_;
  const bool tty_ = isatty(STDOUT_FILENO) == 1;
  std::mutex mutex_;
  tentacle::monitor::HealthBoard board_;
  std::unique_ptr<transport::Reader<tentacle::msg::Health>> reader_;
};

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-monitor",
                         "Shows rate, latency, deadline misses, losses and liveliness of every "
                         "process and topic on a domain.");
  MonitorOptions o;
  app.flags().AddBool("once", "print one snapshot and exit", &o.once);
  app.flags().AddBool("json", "JSON instead of the table (one object per line)", &o.json);
  app.flags().AddInt("interval-ms", "refresh period, ms", &o.interval_ms);
  app.flags().AddDouble("wait", "with --once: seconds to collect reports before printing",
                        &o.wait_s);
  app.flags().AddDouble("duration", "stop after this many seconds (0: until stopped)",
                        &o.duration_s);
  app.set_publish_health(false);  // the monitor watches; it does not clutter its own table
  return tentacle::app::RunServiceWithoutConfig<Monitor>(
      app, argc, argv,
      [&] {
        return o.interval_ms < 10
                   ? "--interval-ms " + std::to_string(o.interval_ms) + " is below 10"
                   : std::string();
      },
      o);
}
