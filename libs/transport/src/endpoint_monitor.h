// The measuring pieces of the endpoint cores: per-instance deadline accounting, the window of a
// service's own latency metric, the writer id of a publication handle, and the checked QoS of a
// new endpoint. Private to the library.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <fastdds/rtps/common/InstanceHandle.h>

#include "tentacle/telemetry/deadline_counter.h"
#include "tentacle/telemetry/endpoint_stats.h"
#include "tentacle/telemetry/latency_window.h"
#include "tentacle/transport/node.h"

namespace tentacle::transport::detail {

using eprosima::fastrtps::rtps::InstanceHandle_t;

/// Deadline misses counted from the gaps of each instance, fixed capacity (no allocation on the
/// data path). Unkeyed topics use the one default handle.
class InstanceDeadlines {
 public:
  static constexpr int kMaxInstances = 16;
  void set_period_ns(std::int64_t period);
  void OnSample(const InstanceHandle_t& handle, std::int64_t now_ns);
  /// The instance's silence from now on is not a miss (unregistered, disposed).
  void Disarm(const InstanceHandle_t& handle, std::int64_t now_ns);
  void DisarmAll(std::int64_t now_ns);
  std::uint64_t Total(std::int64_t now_ns) const;

 private:
  struct Slot {
    InstanceHandle_t handle;
    telemetry::DeadlineCounter counter{0};
    bool used = false;
  };
  Slot* Find(const InstanceHandle_t& handle);

  std::array<Slot, kMaxInstances> slots_{};
  std::int64_t period_ns_ = 0;
  std::uint64_t retired_ = 0;
};

/// A latency metric of the service (Node::Metric), over the same 2 s window as the endpoints.
class WindowMetric final : public LatencyMetric {
 public:
  explicit WindowMetric(std::string name) : name_(std::move(name)) {}
  void Record(double latency_us) override;
  telemetry::MetricSnapshot Snapshot();
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::mutex mutex_;           // the window and the total
  std::mutex snapshot_mutex_;  // scratch_
  telemetry::LatencyWindow window_;
  std::uint64_t total_ = 0;
  std::vector<double> scratch_;
};

/// A stable 64-bit id per writer (FNV-1a over the 16 bytes of its GUID).
std::uint64_t HandleId(const InstanceHandle_t& handle);

/// The QoS of a new endpoint on `topic_name`: the table's or the caller's, checked.
TopicQos EndpointQos(const std::string& topic_name, const EndpointOptions& options);

/// Polls `done` every 5 ms until it holds (true) or `timeout` passes (false).
bool WaitUntil(const std::function<bool()>& done, std::chrono::milliseconds timeout);

}  // namespace tentacle::transport::detail
