// What a Node shares with its endpoint cores: the participant with its publisher, subscriber,
// topics and types, and the registry of what the health reporter reports. Private to the
// library.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "endpoint_monitor.h"
#include "tentacle/transport/node.h"

namespace tentacle::transport::detail {

/// What a raw reader takes from DDS: the payload as received (encapsulation + CDR body) and the
/// same sample deserialized by the generated type (for the header and the checks).
struct RawSample {
  std::vector<std::uint8_t> bytes;  ///< reserved to the type's maximum serialized size
  void* typed = nullptr;            ///< a sample of the topic's generated type
};

}  // namespace tentacle::transport::detail

namespace tentacle::transport {

struct Node::Impl {
  eprosima::fastdds::dds::DomainParticipant* participant = nullptr;
  eprosima::fastdds::dds::Publisher* publisher = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber = nullptr;
  std::mutex entities_mutex;  // topics and types
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics;
  std::map<std::string, eprosima::fastdds::dds::TypeSupport> types;

  std::mutex registry_mutex;
  std::vector<std::unique_ptr<detail::WindowMetric>> metrics;
  std::vector<detail::WriterCore*> writers;
  std::vector<detail::ReaderCore*> readers;
  std::string lifecycle;  // under registry_mutex
  // Fast DDS data sharing (samples handed over in shared memory, bypassing every transport) is
  // kept only with the same-host transports (local, shm). With udp or loopback, or when an XML
  // participant profile chooses the transports (the multi-host rigs), the data takes the
  // transport that was chosen: a cut network link then cuts the data too, as it would between
  // real hosts, instead of two processes of one machine still trading samples in /dev/shm.
  bool data_sharing = true;

  ~Impl();

  /// The topic `name` of type `type_name`, created (and the type registered) on first use;
  /// throws TransportError when the topic exists with another type.
  eprosima::fastdds::dds::Topic* TopicFor(const std::string& name, const std::string& type_name,
                                          const std::function<void*()>& make_type_support);
  /// The registered type support of `type_name` (TopicFor registered it).
  eprosima::fastdds::dds::TypeSupport Type(const std::string& type_name);
  /// Makes the type support of `type_name` deserialize into `sample` as a raw sample (its
  /// payload copied, the typed sample filled beside it) until RemoveRawSample.
  void AddRawSample(const std::string& type_name, detail::RawSample* sample);
  void RemoveRawSample(const std::string& type_name, detail::RawSample* sample);

  // The health registry: a core is in it for its lifetime when it reports health.
  template <class Core>
  void Register(Core* core, std::vector<Core*> Impl::*list) {
    std::lock_guard<std::mutex> lock(registry_mutex);
    (this->*list).push_back(core);
  }
  template <class Core>
  void Unregister(Core* core, std::vector<Core*> Impl::*list) {
    std::lock_guard<std::mutex> lock(registry_mutex);
    auto& vec = this->*list;
    vec.erase(std::remove(vec.begin(), vec.end(), core), vec.end());
  }
};

namespace detail {

// The measuring cores (writer_core.cc, reader_core.cc).
std::unique_ptr<WriterCore> MakeDdsWriterCore(std::shared_ptr<Node::Impl> impl,
                                              std::string source_id, std::string topic_name,
                                              const std::string& type_name,
                                              const std::function<void*()>& make_type_support,
                                              TypeOps ops, const EndpointOptions& options);
std::unique_ptr<ReaderCore> MakeDdsReaderCore(
    std::shared_ptr<Node::Impl> impl, std::string topic_name, const std::string& type_name,
    const std::function<void*()>& make_type_support, TypeOps ops,
    std::function<void(const void*, const ReceiveInfo&)> on_data, const EndpointOptions& options);

}  // namespace detail
}  // namespace tentacle::transport
