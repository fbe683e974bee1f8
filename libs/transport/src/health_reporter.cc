// The health reporter (health_reporter.h): what a Health sample carries and when it is sent.
#include "health_reporter.h"

#include <unistd.h>

#include <algorithm>
#include <string>

#include "tentacle/telemetry/endpoint_stats.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/health_translate.h"

namespace tentacle::transport::detail {

namespace {
std::unique_ptr<Writer<msg::Health>> MakeHealthWriter(Node& node) {
  EndpointOptions options;
  options.report_health = false;  // the reporter does not report itself
  return node.CreateWriter<msg::Health>(topic::kHealth, options);
}
}  // namespace

HealthReporter::HealthReporter(Node& node, std::chrono::milliseconds period)
    : node_(node),
      period_(period),
      start_mono_ns_(MonotonicNs()),
      writer_(MakeHealthWriter(node)),
      thread_([this] { Run(); }) {}

HealthReporter::~HealthReporter() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
  writer_.reset();  // unregisters the health instance
}

void HealthReporter::Publish(std::int64_t mono_ns) {
  telemetry::ProcessHealth report;
  report.process = node_.name();
  char host[64] = {0};
  gethostname(host, sizeof(host) - 1);
  report.host = host;
  report.pid = getpid();
  report.uptime_s = static_cast<double>(mono_ns - start_mono_ns_) / 1e9;
  report.report_interval_s = static_cast<double>(period_.count()) / 1000.0;
  report.endpoints = node_.Snapshot();
  report.metrics = node_.MetricSnapshots();
  report.lifecycle = node_.Lifecycle();
  msg::Health health;
  ToHealthMsg(report, health);
  writer_->Write(health);
}

void HealthReporter::Run() {
  const double assert_hz = std::max(1.0, writer_->qos().liveliness_assert_hz);
  const auto assert_period = std::chrono::microseconds(static_cast<std::int64_t>(1e6 / assert_hz));
  auto next_report = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_report) {
      lock.unlock();
      Publish(MonotonicNs());
      lock.lock();
      next_report += period_;
      if (next_report < now) next_report = now + period_;
    } else {
      lock.unlock();
      writer_->AssertLiveliness();
      lock.lock();
    }
    wake_.wait_until(lock, std::min(next_report, std::chrono::steady_clock::now() + assert_period),
                     [&] { return stop_; });
  }
}

}  // namespace tentacle::transport::detail
