// The measuring pieces of the endpoint cores (endpoint_monitor.h).
#include "endpoint_monitor.h"

#include <thread>

#include "tentacle/transport/clock.h"

namespace tentacle::transport::detail {

void InstanceDeadlines::set_period_ns(std::int64_t period) {
  period_ns_ = period;
  for (auto& slot : slots_) slot.counter.set_period_ns(period);
}

void InstanceDeadlines::OnSample(const InstanceHandle_t& handle, std::int64_t now_ns) {
  Slot* slot = Find(handle);
  if (slot == nullptr) return;
  slot->counter.OnSample(now_ns);
}

void InstanceDeadlines::Disarm(const InstanceHandle_t& handle, std::int64_t now_ns) {
  for (auto& slot : slots_) {
    if (slot.used && slot.handle == handle) slot.counter.Disarm(now_ns);
  }
}

void InstanceDeadlines::DisarmAll(std::int64_t now_ns) {
  for (auto& slot : slots_) {
    if (slot.used) slot.counter.Disarm(now_ns);
  }
}

std::uint64_t InstanceDeadlines::Total(std::int64_t now_ns) const {
  std::uint64_t total = retired_;
  for (const auto& slot : slots_) {
    if (slot.used) total += slot.counter.Total(now_ns);
  }
  return total;
}

InstanceDeadlines::Slot* InstanceDeadlines::Find(const InstanceHandle_t& handle) {
  Slot* free_slot = nullptr;
  for (auto& slot : slots_) {
    if (slot.used && slot.handle == handle) return &slot;
    if (!slot.used && free_slot == nullptr) free_slot = &slot;
  }
  if (free_slot == nullptr) {
    // More instances than slots: recycle a disarmed one, keeping its count.
    for (auto& slot : slots_) {
      if (!slot.counter.armed()) {
        retired_ += slot.counter.Total(0);
        free_slot = &slot;
        break;
      }
    }
    if (free_slot == nullptr) return nullptr;
  }
  free_slot->used = true;
  free_slot->handle = handle;
  free_slot->counter = telemetry::DeadlineCounter(period_ns_);
  return free_slot;
}

void WindowMetric::Record(double latency_us) {
  std::lock_guard<std::mutex> lock(mutex_);
  window_.Add(RealtimeNs(), latency_us);
  ++total_;
}

telemetry::MetricSnapshot WindowMetric::Snapshot() {
  // Reports may come from the health thread and from Node::MetricSnapshots() at once: the
  // scratch copy is theirs in turn (Record() only waits for the copy, not the percentiles).
  std::lock_guard<std::mutex> snapshot_lock(snapshot_mutex_);
  telemetry::MetricSnapshot snap;
  snap.name = name_;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    window_.Collect(RealtimeNs(), scratch_);
    snap.total = total_;
  }
  const auto summary = telemetry::Summarize(scratch_);
  snap.p50_us = summary.p50_us;
  snap.p99_us = summary.p99_us;
  snap.max_us = summary.max_us;
  snap.window_count = static_cast<std::uint32_t>(summary.count);
  return snap;
}

std::uint64_t HandleId(const InstanceHandle_t& handle) {
  std::uint64_t hash = 1469598103934665603ULL;
  for (std::size_t i = 0; i < 16; ++i) {
    hash ^= static_cast<std::uint8_t>(handle.value[i]);
    hash *= 1099511628211ULL;
  }
  return hash;
}

TopicQos EndpointQos(const std::string& topic_name, const EndpointOptions& options) {
  TopicQos qos = options.use_table ? QosFor(topic_name) : options.qos;
  qos.topic = topic_name;
  const std::string problem = Validate(qos);
  if (!problem.empty()) throw TransportError("invalid QoS: " + problem);
  return qos;
}

bool WaitUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

}  // namespace tentacle::transport::detail
