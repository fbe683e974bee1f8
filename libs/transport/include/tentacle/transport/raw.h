// Raw endpoints: a reader of any Tentacle topic that hands over each sample's serialized payload
// exactly as received (the RTPS encapsulation header and the CDR body: MCAP's `cdr` message
// encoding), and a writer that publishes such bytes again. They use the topic's QoS and report
// health like the typed Reader<T>/Writer<T> (the same measuring cores: rate, hop and chain
// latency from the header, lost samples from its sequence numbers, deadline misses), and look the
// type up in the topic catalog generated from idl/ (tentacle/msg/topic_catalog.h), so the
// recorder and the replayer need no per-topic code. Node::CreateRawReader and
// Node::CreateRawWriter (node.h) make them.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "tentacle/transport/endpoint.h"

namespace tentacle::transport {

/// One received sample: `data` (`size` bytes: encapsulation + CDR) and its deserialized header,
/// both valid during the callback only.
struct SerializedSample {
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  const msg::Header* header = nullptr;
};

namespace detail {
/// Reads a recorded payload into the writer's own sample of the topic's type (raw_endpoints.cc).
class PayloadDecoder {
 public:
  virtual ~PayloadDecoder() = default;
  /// The sample `data` deserializes to, or nullptr when it is not a sample of the type.
  virtual void* Decode(const std::uint8_t* data, std::size_t size) = 0;
};
}  // namespace detail

class RawWriter {
 public:
  RawWriter(std::unique_ptr<detail::PayloadDecoder> decoder,
            std::unique_ptr<detail::WriterCore> core)
      : decoder_(std::move(decoder)), core_(std::move(core)) {}

  /// Publishes the sample serialized in `data` (`size` bytes: encapsulation + CDR, as a raw
  /// reader handed it over or a recording holds it). Its header becomes this writer's, as
  /// Writer<T>::Write sets it: source id, next sequence number, source time now, origin time =
  /// `origin_time_ns` (or the source time when 0), so readers measure the republication like
  /// any live sample. False when the bytes are no sample of the topic's type or DDS refused.
  /// Allocation-free for payloads within the type's bound; one thread at a time.
  bool Write(const std::uint8_t* data, std::size_t size, std::int64_t origin_time_ns = 0) {
    void* sample = decoder_->Decode(data, size);
    return sample != nullptr && core_->Write(sample, origin_time_ns);
  }
  std::uint32_t matched() const { return core_->matched(); }
  bool WaitForMatched(std::uint32_t count, std::chrono::milliseconds timeout) {
    return core_->WaitForMatched(count, timeout);
  }
  const TopicQos& qos() const { return core_->qos(); }

 private:
  std::unique_ptr<detail::PayloadDecoder> decoder_;  // before core_: outlives its writes
  std::unique_ptr<detail::WriterCore> core_;
};

}  // namespace tentacle::transport
