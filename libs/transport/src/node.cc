// The Node: its participant, topics and types (Node::Impl, shared with the endpoint cores), the
// registry of what the health reporter reports, and the factories of the measuring cores.
// Participant setup is in participant.cc, the cores in writer_core.cc and reader_core.cc, the
// reporter in health_reporter.cc.
#include <algorithm>
#include <mutex>
#include <utility>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>

#include "health_reporter.h"
#include "node_impl.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/participant.h"

namespace tentacle::transport {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::InstanceHandle_t;

namespace {

// The type support of every topic: the generated one, with getKey() serialised and raw samples.
//
// fastddsgen's getKey() computes the key in buffers that are members of the type support, and one
// type support serves every writer and reader of its type in the participant: a process that
// writes and reads a keyed topic (health, in the monitor and the session) computed keys in two
// threads at once over the same buffers (found by ThreadSanitizer on the whole rig).
//
// Raw readers (raw_endpoints.cc) need the payload as received. A participant has one type support
// per type name, and a raw reader must use the real name to match the writers, while the same
// process may write that type (the recorder publishes health and records it): so the one type
// support knows the raw readers' samples by address and copies the payload into them (besides
// deserializing it), and treats every other pointer as a sample of the generated type.
class KeyGuardedType final : public dds::TopicDataType {
 public:
  explicit KeyGuardedType(dds::TopicDataType* generated) : inner_(generated) {
    setName(inner_->getName());
    m_typeSize = inner_->m_typeSize;
    m_isGetKeyDefined = inner_->m_isGetKeyDefined;
    // Discovery carries the type's TypeInformation (identifiers and dependencies; the TypeLookup
    // server, participant.cc, gives the type objects on request), never the complete TypeObject:
    // a participant that receives one builds a DynamicType from it in its discovery thread, and
    // 2.9.1's TypeObjectFactory is not safe for that (a process crashed in
    // TypeObjectFactory::add_type_identifier while another registered its types).
    auto_fill_type_object(false);
    auto_fill_type_information(true);
    if (inner_->type_information()) type_information(*inner_->type_information());
  }
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    return inner_->serialize(data, payload);
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    if (detail::RawSample* raw = FindRaw(data)) {
      raw->bytes.assign(payload->data, payload->data + payload->length);
      try {
        return inner_->deserialize(payload, raw->typed);
      } catch (const std::exception&) {
        return false;  // a payload the type cannot read (a bound exceeded)
      }
    }
    return inner_->deserialize(payload, data);
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return inner_->getSerializedSizeProvider(data);
  }
  void* createData() override { return inner_->createData(); }
  void deleteData(void* data) override { inner_->deleteData(data); }
  bool getKey(void* data, InstanceHandle_t* handle, bool force_md5) override {
    if (detail::RawSample* raw = FindRaw(data)) data = raw->typed;
    std::lock_guard<std::mutex> lock(key_mutex_);
    return inner_->getKey(data, handle, force_md5);
  }
  bool is_bounded() const override { return inner_->is_bounded(); }
  bool is_plain() const override { return inner_->is_plain(); }
  bool construct_sample(void* memory) const override { return inner_->construct_sample(memory); }

  void AddRaw(detail::RawSample* sample) {
    std::lock_guard<std::mutex> lock(raw_mutex_);
    raw_.push_back(sample);
  }
  void RemoveRaw(detail::RawSample* sample) {
    std::lock_guard<std::mutex> lock(raw_mutex_);
    raw_.erase(std::remove(raw_.begin(), raw_.end(), sample), raw_.end());
  }

 private:
  // A handful of raw readers per type at most: a linear search under a mutex costs nothing
  // beside a DDS take.
  detail::RawSample* FindRaw(const void* data) {
    std::lock_guard<std::mutex> lock(raw_mutex_);
    for (detail::RawSample* raw : raw_) {
      if (raw == data) return raw;
    }
    return nullptr;
  }

  std::unique_ptr<dds::TopicDataType> inner_;
  std::mutex key_mutex_;
  std::mutex raw_mutex_;
  std::vector<detail::RawSample*> raw_;
};

// Every topic type's type objects, registered with Fast DDS's factory once, before the first
// participant and its discovery threads exist (the factory is not thread-safe in 2.9.1).
template <class... T>
void RegisterTypeObjects(const std::tuple<T...>*) {
  static std::once_flag once;
  std::call_once(once, [] { (MsgTraits<T>::RegisterTypeObjects(), ...); });
}

KeyGuardedType& Guarded(const dds::TypeSupport& type) {
  return *static_cast<KeyGuardedType*>(type.get());
}

}  // namespace

Node::Impl::~Impl() {
  if (participant != nullptr) {
    participant->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
}

dds::Topic* Node::Impl::TopicFor(const std::string& name, const std::string& type_name,
                                 const std::function<void*()>& make_type_support) {
  std::lock_guard<std::mutex> lock(entities_mutex);
  auto found = topics.find(name);
  if (found != topics.end()) {
    if (found->second->get_type_name() != type_name) {
      throw TransportError("topic '" + name + "' is already used with type '" +
                           found->second->get_type_name() + "', not '" + type_name + "'");
    }
    return found->second;
  }
  if (types.find(type_name) == types.end()) {
    dds::TypeSupport type(
        new KeyGuardedType(static_cast<dds::TopicDataType*>(make_type_support())));
    if (type.register_type(participant) != ReturnCode_t::RETCODE_OK) {
      throw TransportError("cannot register type '" + type_name + "'");
    }
    types.emplace(type_name, type);
  }
  dds::Topic* topic = participant->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw TransportError("cannot create topic '" + name + "'");
  topics.emplace(name, topic);
  return topic;
}

dds::TypeSupport Node::Impl::Type(const std::string& type_name) {
  std::lock_guard<std::mutex> lock(entities_mutex);
  return types.at(type_name);
}

void Node::Impl::AddRawSample(const std::string& type_name, detail::RawSample* sample) {
  Guarded(Type(type_name)).AddRaw(sample);
}

void Node::Impl::RemoveRawSample(const std::string& type_name, detail::RawSample* sample) {
  Guarded(Type(type_name)).RemoveRaw(sample);
}

Node::Node(NodeOptions options) : name_(std::move(options.name)) {
  if (name_.empty()) throw TransportError("node name is empty");
  RegisterTypeObjects(static_cast<const TopicTypes*>(nullptr));
  RouteFastDdsLog();
  if (name_.size() > 63) throw TransportError("node name '" + name_ + "' is longer than 63");
  domain_id_ = ResolveDomain(options.domain_id);
  transport_ = ResolveTransport(options.transport);
  LoadProfiles(options.profiles_file);

  bool transport_from_profile = false;
  dds::DomainParticipantQos pqos = NodeParticipantQos(name_, &transport_, &transport_from_profile);
  const SecuritySettings security =
      ResolveSecurity(options.security_dir, options.security_identity, name_);
  secured_ = !security.dir.empty();
  if (secured_) ApplySecurity(pqos, security);
  impl_ = std::make_shared<Impl>();
  // Fast DDS delivers secured topics through the transports only (no data sharing).
  impl_->data_sharing = !transport_from_profile && !secured_ &&
                        (transport_ == TransportKind::kLocal || transport_ == TransportKind::kShm);
  impl_->participant = dds::DomainParticipantFactory::get_instance()->create_participant(
      static_cast<dds::DomainId_t>(domain_id_), pqos);
  if (impl_->participant == nullptr) {
    if (secured_) {
      throw TransportError("DDS Security refused the participant of identity '" +
                           security.identity + "' (" + security.dir + ") on domain " +
                           std::to_string(domain_id_) + "; Fast DDS's log above says why");
    }
    throw TransportError("cannot create a participant on domain " + std::to_string(domain_id_) +
                         " with transport '" + std::string(TransportName(transport_)) + "'");
  }
  impl_->publisher = impl_->participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  impl_->subscriber = impl_->participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (impl_->publisher == nullptr || impl_->subscriber == nullptr) {
    throw TransportError("cannot create publisher/subscriber");
  }
  if (options.publish_health) {
    reporter_ = std::make_unique<detail::HealthReporter>(*this, options.health_period);
  }
}

Node::~Node() {
  reporter_.reset();  // before the registry it reads
  // Endpoints still alive keep the participant (Impl) alive until they are destroyed.
}

std::vector<EndpointSnapshot> Node::Snapshot() {
  const std::int64_t now = MonotonicNs();
  std::lock_guard<std::mutex> lock(impl_->registry_mutex);
  std::vector<EndpointSnapshot> snaps;
  snaps.reserve(impl_->writers.size() + impl_->readers.size());
  for (auto* writer : impl_->writers) snaps.push_back(writer->Snapshot(now));
  for (auto* reader : impl_->readers) snaps.push_back(reader->Snapshot(now));
  return snaps;
}

LatencyMetric& Node::Metric(const std::string& name) {
  std::lock_guard<std::mutex> lock(impl_->registry_mutex);
  for (auto& metric : impl_->metrics) {
    if (metric->name() == name) return *metric;
  }
  impl_->metrics.push_back(std::make_unique<detail::WindowMetric>(name));
  return *impl_->metrics.back();
}

void Node::SetLifecycle(const std::string& state) {
  std::lock_guard<std::mutex> lock(impl_->registry_mutex);
  impl_->lifecycle = state;
}

std::string Node::Lifecycle() {
  std::lock_guard<std::mutex> lock(impl_->registry_mutex);
  return impl_->lifecycle;
}

std::vector<telemetry::MetricSnapshot> Node::MetricSnapshots() {
  std::vector<detail::WindowMetric*> metrics;
  {
    std::lock_guard<std::mutex> lock(impl_->registry_mutex);
    for (auto& metric : impl_->metrics) metrics.push_back(metric.get());
  }
  std::vector<telemetry::MetricSnapshot> snaps;
  for (auto* metric : metrics) snaps.push_back(metric->Snapshot());
  return snaps;
}

std::unique_ptr<detail::WriterCore> Node::MakeWriterCore(std::string_view topic,
                                                         const std::string& type_name,
                                                         std::function<void*()> make_type_support,
                                                         detail::TypeOps ops,
                                                         const EndpointOptions& options) {
  return detail::MakeDdsWriterCore(impl_, name_, std::string(topic), type_name, make_type_support,
                                   std::move(ops), options);
}

std::unique_ptr<detail::ReaderCore> Node::MakeReaderCore(
    std::string_view topic, const std::string& type_name, std::function<void*()> make_type_support,
    detail::TypeOps ops, std::function<void(const void*, const ReceiveInfo&)> on_data,
    const EndpointOptions& options) {
  return detail::MakeDdsReaderCore(impl_, std::string(topic), type_name, make_type_support,
                                   std::move(ops), std::move(on_data), options);
}

// An observer's reader QoS (the recorder's, the live view's): the table's depth, but best effort
// and volatile on every topic, so that no publisher ever waits for an observer. A reliable reader
// that falls behind makes a reliable writer whose history is full of unacknowledged samples block
// in write (up to its max_blocking_time): the rig's grasp lost its contact cue that way (haptics'
// TactorState writer stalled behind the recorder). What a best-effort reader misses is counted
// as lost all the same (the headers' sequence numbers); a transient-local topic's last sample
// from before the observer started is not delivered to it. No data sharing: through the
// shared-memory port, what the observer has not taken yet waits in its port's queue (8 192
// messages, the transport's), not in the writer's history, which the writer overwrites after
// 100 ms. No deadline: observers take their samples late by design (the recorder in batches);
// the loop's processes judge the deadlines. Automatic liveliness with no lease (compatible with
// any writer's): a reader with a lease asserts the writer's liveliness on every sample, and Fast
// DDS 2.9 then re-arms a timer and wakes its event thread, once per sample (perf: half the
// recorder's context switches). An observer needs no liveliness: what it misses shows as gaps.
EndpointOptions ObserverReaderOptions(std::string_view topic) {
  EndpointOptions options;
  options.use_table = false;
  options.qos = QosFor(topic);
  options.qos.reliability = Reliability::kBestEffort;
  options.qos.durability = Durability::kVolatile;
  options.qos.deadline_ms = 0;
  options.qos.liveliness = Liveliness::kAutomatic;
  options.qos.lease_ms = 0;
  options.data_sharing = false;
  return options;
}

}  // namespace tentacle::transport
