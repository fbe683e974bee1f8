// Raw readers and writers (raw.h) on the measuring cores of reader_core.cc and writer_core.cc:
// every topic type of idl/ type-erased once (TopicTypes, generated), looked up through the topic
// catalog. A raw reader's sample is a RawSample that the participant's type support fills with
// the payload as received (node.cc, KeyGuardedType); a raw writer deserializes the bytes it is
// given into a sample of the type and writes that, so its header is set like any writer's.
#include <cstring>
#include <utility>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "header.h"
#include "node_impl.h"
#include "tentacle/msg/topic_catalog.h"

namespace tentacle::transport {
namespace {

namespace dds = eprosima::fastdds::dds;

// One topic type, erased: its name, a factory of its type support, and its sample operations.
struct ErasedType {
  std::string name;
  std::function<void*()> make_type_support;
  detail::TypeOps ops;
};

template <class T>
ErasedType Erase() {
  return {typename MsgTraits<T>::PubSubType().getName(), &detail::NewTypeSupport<T>,
          detail::OpsFor<T>()};
}

template <class... T>
std::vector<ErasedType> EraseAll(const std::tuple<T...>*) {
  return {Erase<T>()...};
}

// The erased type that `topic` carries, per the catalog.
const ErasedType& TypeOfTopic(std::string_view topic) {
  static const std::vector<ErasedType> types = EraseAll(static_cast<const TopicTypes*>(nullptr));
  for (const auto& entry : msg::kTopicCatalog) {
    if (entry.topic != topic) continue;
    for (const auto& type : types) {
      if (type.name == entry.type_name) return type;
    }
    throw TransportError("topic '" + std::string(topic) + "': type '" +
                         std::string(entry.type_name) + "' has no generated type");
  }
  throw TransportError("no raw endpoint for topic '" + std::string(topic) +
                       "': it is not in the topic catalog (idl/)");
}

// The raw sample's operations: the payload buffer beside a sample of the type, known to the
// participant's type support (so that it copies the payload in) for the sample's lifetime.
detail::TypeOps RawOps(std::shared_ptr<Node::Impl> impl, const ErasedType& type) {
  detail::TypeOps ops;
  ops.create = [impl, &type] {
    auto* raw = new detail::RawSample();
    raw->bytes.reserve(impl->Type(type.name)->m_typeSize);
    raw->typed = type.ops.create();
    impl->AddRawSample(type.name, raw);
    return static_cast<void*>(raw);
  };
  ops.destroy = [impl, &type](void* p) {
    auto* raw = static_cast<detail::RawSample*>(p);
    impl->RemoveRawSample(type.name, raw);
    type.ops.destroy(raw->typed);
    delete raw;
  };
  ops.copy = [&type](void* dst, const void* src) {
    auto* to = static_cast<detail::RawSample*>(dst);
    const auto* from = static_cast<const detail::RawSample*>(src);
    to->bytes = from->bytes;
    type.ops.copy(to->typed, from->typed);
  };
  ops.header = [&type](void* p) -> msg::Header& {
    return type.ops.header(static_cast<detail::RawSample*>(p)->typed);
  };
  return ops;
}

class TypedPayloadDecoder final : public detail::PayloadDecoder {
 public:
  TypedPayloadDecoder(dds::TypeSupport type, const ErasedType& erased)
      : type_(std::move(type)), erased_(erased), payload_(type_->m_typeSize) {
    sample_ = erased_.ops.create();
  }
  ~TypedPayloadDecoder() override { erased_.ops.destroy(sample_); }

  void* Decode(const std::uint8_t* data, std::size_t size) override {
    if (data == nullptr || size < 4 || size > UINT32_MAX) return nullptr;
    const auto length = static_cast<std::uint32_t>(size);
    if (length > payload_.max_size) payload_.reserve(length);  // beyond the type's usual bound
    std::memcpy(payload_.data, data, size);
    payload_.length = length;
    payload_.pos = 0;
    try {
      return type_->deserialize(&payload_, sample_) ? sample_ : nullptr;
    } catch (const std::exception&) {
      return nullptr;  // a bound exceeded
    }
  }

 private:
  dds::TypeSupport type_;
  const ErasedType& erased_;
  eprosima::fastrtps::rtps::SerializedPayload_t payload_;
  void* sample_ = nullptr;
};

}  // namespace

std::unique_ptr<RawReader> Node::CreateRawReader(
    std::string_view topic,
    std::function<void(const SerializedSample&, const ReceiveInfo&)> on_data,
    EndpointOptions options) {
  const ErasedType& type = TypeOfTopic(topic);
  auto erased = [cb = std::move(on_data), header = type.ops.header](const void* sample,
                                                                    const ReceiveInfo& info) {
    const auto* raw = static_cast<const detail::RawSample*>(sample);
    SerializedSample serialized;
    serialized.data = raw->bytes.data();
    serialized.size = raw->bytes.size();
    serialized.header = &header(raw->typed);
    cb(serialized, info);
  };
  auto core = MakeReaderCore(topic, type.name, type.make_type_support, RawOps(impl_, type),
                             std::move(erased), options);
  return std::make_unique<RawReader>(std::move(core));
}

std::unique_ptr<RawWriter> Node::CreateRawWriter(std::string_view topic, EndpointOptions options) {
  const ErasedType& type = TypeOfTopic(topic);
  auto core = MakeWriterCore(topic, type.name, type.make_type_support, type.ops, options);
  auto decoder = std::make_unique<TypedPayloadDecoder>(impl_->Type(type.name), type);
  return std::make_unique<RawWriter>(std::move(decoder), std::move(core));
}

}  // namespace tentacle::transport
