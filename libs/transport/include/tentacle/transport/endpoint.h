// Type-erased writer and reader cores (src/writer_core.cc, src/reader_core.cc measure every
// figure); the typed Writer<T>/Reader<T> of writer.h are thin wrappers over them.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>

#include "tentacle/telemetry/endpoint_stats.h"
#include "tentacle/transport/qos_table.h"

namespace tentacle::msg {
class Header;
}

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
  virtual EndpointSnapshot Snapshot(std::int64_t mono_ns) = 0;
};

class ReaderCore {
 public:
  virtual ~ReaderCore() = default;
  virtual std::uint32_t matched() const = 0;
  virtual std::uint32_t alive_writers() const = 0;
  virtual bool WaitForMatched(std::uint32_t count, std::chrono::milliseconds timeout) = 0;
  virtual const TopicQos& qos() const = 0;
  virtual EndpointSnapshot Snapshot(std::int64_t mono_ns) = 0;
  /// Called on the DDS thread when a writer's liveliness changes (publication id, alive now).
  virtual void SetLivelinessCallback(std::function<void(std::uint64_t, bool)> callback) = 0;
};

/// Type-erased hooks the typed Writer/Reader give the core.
struct TypeOps {
  std::function<void*()> create;                 // new sample
  std::function<void(void*)> destroy;            // delete sample
  std::function<void(void*, const void*)> copy;  // *dst = *src
  std::function<msg::Header&(void*)> header;     // sample's header
};

template <class T>
TypeOps OpsFor() {
  TypeOps ops;
  ops.create = [] { return static_cast<void*>(new T()); };
  ops.destroy = [](void* p) { delete static_cast<T*>(p); };
  ops.copy = [](void* dst, const void* src) {
    *static_cast<T*>(dst) = *static_cast<const T*>(src);
  };
  ops.header = [](void* p) -> msg::Header& { return static_cast<T*>(p)->header(); };
  return ops;
}

}  // namespace tentacle::transport::detail
