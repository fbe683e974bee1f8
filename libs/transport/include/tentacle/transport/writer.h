// Typed writer: fills the common header and writes; every figure is measured by the core.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>

#include "tentacle/transport/endpoint.h"
#include "tentacle/transport/msg_traits.h"
#include "tentacle/transport/node.h"

namespace tentacle::transport {

template <class T>
class Writer {
 public:
  explicit Writer(std::unique_ptr<detail::WriterCore> core) : core_(std::move(core)) {}

  /// Sets the header (source id, next sequence number, source time now, origin time =
  /// `origin_time_ns`, or the source time when 0) and publishes. Returns false when DDS refused.
  bool Write(T& sample, std::int64_t origin_time_ns = 0) {
    return core_->Write(&sample, origin_time_ns);
  }
  void AssertLiveliness() { core_->AssertLiveliness(); }
  std::uint32_t matched() const { return core_->matched(); }
  bool WaitForMatched(std::uint32_t count, std::chrono::milliseconds timeout) {
    return core_->WaitForMatched(count, timeout);
  }
  const TopicQos& qos() const { return core_->qos(); }

 private:
  std::unique_ptr<detail::WriterCore> core_;
};

template <class T>
class Reader {
 public:
  explicit Reader(std::unique_ptr<detail::ReaderCore> core) : core_(std::move(core)) {}

  std::uint32_t matched() const { return core_->matched(); }
  std::uint32_t alive_writers() const { return core_->alive_writers(); }
  bool WaitForMatched(std::uint32_t count, std::chrono::milliseconds timeout) {
    return core_->WaitForMatched(count, timeout);
  }
  const TopicQos& qos() const { return core_->qos(); }
  /// Called on a DDS thread when a writer's liveliness changes: (publication id, alive).
  void OnLiveliness(std::function<void(std::uint64_t, bool)> callback) {
    core_->SetLivelinessCallback(std::move(callback));
  }

 private:
  std::unique_ptr<detail::ReaderCore> core_;
};

namespace detail {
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
}  // namespace detail

template <class T>
std::unique_ptr<Writer<T>> Node::CreateWriter(std::string_view topic, EndpointOptions options) {
  using PubSub = typename MsgTraits<T>::PubSubType;
  auto core = MakeWriterCore(
      topic, PubSub().getName(), [] { return static_cast<void*>(new PubSub()); },
      detail::OpsFor<T>(), options);
  return std::make_unique<Writer<T>>(std::move(core));
}

template <class T>
std::unique_ptr<Reader<T>> Node::CreateReader(
    std::string_view topic, std::function<void(const T&, const ReceiveInfo&)> on_data,
    EndpointOptions options) {
  using PubSub = typename MsgTraits<T>::PubSubType;
  auto erased = [cb = std::move(on_data)](const void* sample, const ReceiveInfo& info) {
    cb(*static_cast<const T*>(sample), info);
  };
  auto core = MakeReaderCore(
      topic, PubSub().getName(), [] { return static_cast<void*>(new PubSub()); },
      detail::OpsFor<T>(), std::move(erased), options);
  return std::make_unique<Reader<T>>(std::move(core));
}

}  // namespace tentacle::transport
