// Type-erased writer and reader cores; the typed Writer<T>/Reader<T> are thin wrappers.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "tentacle/telemetry/endpoint_stats.h"
#include "tentacle/transport/qos_table.h"

namespace tentacle::transport::detail {

using telemetry::EndpointSnapshot;
using telemetry::ReceiveInfo;

class WriterCore {
 public:
  virtual ~WriterCore() = default;
  /// Fills the header and writes; false when DDS refused the sample.
  virtual bool Write(void* sample, std::int64_t origin_time_ns) = 0;
  /// Asserts liveliness without writing (MANUAL_BY_TOPIC topics).
  virtual void AssertLiveliness() = 0;
  virtual std::uint32_t matched() const = 0;
  virtual bool WaitForMatched(std::uint32_t count, std::chrono::milliseconds timeout) = 0;
  virtual const TopicQos& qos() const = 0;
  virtual EndpointSnapshot Snapshot(std::int64_t mono_ns, double interval_s) = 0;
};

class ReaderCore {
 public:
  virtual ~ReaderCore() = default;
  virtual std::uint32_t matched() const = 0;
  virtual std::uint32_t alive_writers() const = 0;
  virtual bool WaitForMatched(std::uint32_t count, std::chrono::milliseconds timeout) = 0;
  virtual const TopicQos& qos() const = 0;
  virtual EndpointSnapshot Snapshot(std::int64_t mono_ns, double interval_s) = 0;
  /// Called on the DDS thread when a writer's liveliness changes (publication id, alive now).
  virtual void SetLivelinessCallback(std::function<void(std::uint64_t, bool)> callback) = 0;
};

}  // namespace tentacle::transport::detail
