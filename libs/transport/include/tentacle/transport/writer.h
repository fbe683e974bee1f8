// Typed writer and reader: thin wrappers over the measuring cores. Node::CreateWriter and
// Node::CreateReader (node.h) make them.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>

#include "tentacle/transport/endpoint.h"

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

}  // namespace tentacle::transport
