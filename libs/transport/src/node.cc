// The DDS side of the transport: participant setup, QoS conversion, the measuring writer and
// reader cores, and the health reporter.
//
// Traps of Fast DDS 2.9.1 handled here (docs/transport.md has the details):
//  - a malformed XML profile only logs and falls back to defaults: we load the file ourselves
//    and fail on error;
//  - an offered-deadline miss calls the writer's own listener even if the mask says otherwise:
//    every writer gets a listener;
//  - requested-deadline misses keep firing after the writer is gone: misses are counted only
//    while a matched writer is alive, and writers of keyed topics unregister their instances.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <thread>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <spdlog/spdlog.h>

#include "healthPubSubTypes.h"
#include "tentacle/telemetry/deadline_counter.h"
#include "tentacle/telemetry/latency_window.h"
#include "tentacle/telemetry/rate_meter.h"
#include "tentacle/telemetry/sequence_tracker.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/endpoint.h"
#include "tentacle/transport/health_translate.h"
#include "tentacle/transport/node.h"
#include "tentacle/transport/qos_convert.h"

namespace tentacle::transport {

namespace dds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::InstanceHandle_t;

namespace {

// The type support of every topic: the generated one, with getKey() serialised. fastddsgen's
// getKey() computes the key in buffers that are members of the type support, and one type
// support serves every writer and reader of its type in the participant: a process that writes
// and reads a keyed topic (health, in the monitor and the session) computed keys in two threads
// at once over the same buffers (found by ThreadSanitizer on the whole rig). Everything else is
// passed through unchanged.
class KeyGuardedType final : public dds::TopicDataType {
 public:
  explicit KeyGuardedType(dds::TopicDataType* generated) : inner_(generated) {
    setName(inner_->getName());
    m_typeSize = inner_->m_typeSize;
    m_isGetKeyDefined = inner_->m_isGetKeyDefined;
    auto_fill_type_object(inner_->auto_fill_type_object());
    auto_fill_type_information(inner_->auto_fill_type_information());
    if (inner_->type_identifier()) type_identifier(*inner_->type_identifier());
    if (inner_->type_object()) type_object(*inner_->type_object());
    if (inner_->type_information()) type_information(*inner_->type_information());
  }
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    return inner_->serialize(data, payload);
  }
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override {
    return inner_->deserialize(payload, data);
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return inner_->getSerializedSizeProvider(data);
  }
  void* createData() override { return inner_->createData(); }
  void deleteData(void* data) override { inner_->deleteData(data); }
  bool getKey(void* data, InstanceHandle_t* handle, bool force_md5) override {
    std::lock_guard<std::mutex> lock(key_mutex_);
    return inner_->getKey(data, handle, force_md5);
  }
  bool is_bounded() const override { return inner_->is_bounded(); }
  bool is_plain() const override { return inner_->is_plain(); }
  bool construct_sample(void* memory) const override { return inner_->construct_sample(memory); }

 private:
  std::unique_ptr<dds::TopicDataType> inner_;
  std::mutex key_mutex_;
};

std::uint64_t HandleId(const InstanceHandle_t& handle) {
  // FNV-1a over the 16 bytes of the GUID: a stable 64-bit id per writer.
  std::uint64_t hash = 1469598103934665603ULL;
  for (std::size_t i = 0; i < 16; ++i) {
    hash ^= static_cast<std::uint8_t>(handle.value[i]);
    hash *= 1099511628211ULL;
  }
  return hash;
}

// Routes Fast DDS's own log through spdlog, so every line of a process has one format.
class SpdlogConsumer final : public dds::LogConsumer {
 public:
  void Consume(const dds::Log::Entry& entry) override {
    const char* category = entry.context.category != nullptr ? entry.context.category : "";
    // 2.9.1 logs this as an error on the first sample of every instance of a keyed topic with a
    // deadline (the instance is not in the history yet); deadlines work from the next sample on,
    // and the transport counts its own misses anyway. Registering the instance first instead
    // loses samples in 2.9.1, so the message is demoted rather than avoided.
    if (entry.message.find("Could not set") != std::string::npos &&
        entry.message.find("next deadline") != std::string::npos) {
      spdlog::debug("fastdds [{}] {} (first sample of a keyed instance)", category, entry.message);
      return;
    }
    switch (entry.kind) {
      case dds::Log::Kind::Error:
        spdlog::error("fastdds [{}] {}", category, entry.message);
        break;
      case dds::Log::Kind::Warning:
        spdlog::warn("fastdds [{}] {}", category, entry.message);
        break;
      default:
        spdlog::debug("fastdds [{}] {}", category, entry.message);
        break;
    }
  }
};

void RouteFastDdsLog() {
  static std::once_flag once;
  std::call_once(once, [] {
    dds::Log::ClearConsumers();
    dds::Log::RegisterConsumer(std::make_unique<SpdlogConsumer>());
    // Fast DDS warnings (e.g. the unmatching on every shutdown) only at debug level.
    dds::Log::SetVerbosity(spdlog::get_level() <= spdlog::level::debug ? dds::Log::Kind::Warning
                                                                        : dds::Log::Kind::Error);
  });
}

std::string EnvOr(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return (value != nullptr && *value != '\0') ? std::string(value) : fallback;
}

int ResolveDomain(int requested) {
  if (requested >= 0) {
    if (requested > 232) throw TransportError("domain id " + std::to_string(requested) +
                                              " is out of range 0..232");
    return requested;
  }
  const std::string env = EnvOr("TENTACLE_DOMAIN", "0");
  char* end = nullptr;
  long value = std::strtol(env.c_str(), &end, 10);
  if (end == env.c_str() || *end != '\0' || value < 0 || value > 232) {
    throw TransportError("TENTACLE_DOMAIN='" + env + "' is not a domain id in 0..232");
  }
  return static_cast<int>(value);
}

// Loads the XML profiles once per process. Fast DDS's own load_profiles() only logs a malformed
// file; here it is an error that names the file.
void LoadProfiles(const std::string& explicit_file) {
  static std::mutex mutex;
  static std::string loaded;
  std::lock_guard<std::mutex> lock(mutex);
  std::string file = explicit_file;
  const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  if (file.empty() && env != nullptr) file = env;
  auto* factory = dds::DomainParticipantFactory::get_instance();
  if (file.empty() || file == loaded) {
    factory->load_profiles();
    return;
  }
  std::ifstream probe(file);
  if (!probe) throw TransportError("QoS profiles file '" + file + "' cannot be read");
  // Keep Fast DDS from loading the same file again (and logging duplicates) on its own.
  if (env != nullptr) unsetenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  factory->load_profiles();
  if (factory->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK) {
    throw TransportError("QoS profiles file '" + file +
                         "' is malformed (Fast DDS rejected it; see the log above)");
  }
  loaded = file;
}

void ApplyTransport(dds::DomainParticipantQos& qos, TransportKind kind) {
  using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
  using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
  auto& transport = qos.transport();
  auto shm = [] {
    auto descriptor = std::make_shared<SharedMemTransportDescriptor>();
    // The 512 KiB default recycles buffers still in use at 1 kHz with reliable history.
    descriptor->segment_size(4 * 1024 * 1024);
    return descriptor;
  };
  auto loopback_udp = [&]() {
    auto udp = std::make_shared<UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    // Unicast discovery to 127.0.0.1: reach up to 64 participants on this host.
    udp->maxInitialPeersRange = 64;
    transport.user_transports.push_back(udp);
    eprosima::fastrtps::rtps::Locator_t peer;
    peer.kind = LOCATOR_KIND_UDPv4;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
    qos.wire_protocol().builtin.initialPeersList.push_back(peer);
  };
  switch (kind) {
    case TransportKind::kLocal:
      transport.use_builtin_transports = false;
      transport.user_transports.push_back(shm());
      loopback_udp();
      break;
    case TransportKind::kShm:
      transport.use_builtin_transports = false;
      transport.user_transports.push_back(shm());
      break;
    case TransportKind::kLoopback:
      transport.use_builtin_transports = false;
      loopback_udp();
      break;
    case TransportKind::kUdp:
      transport.use_builtin_transports = true;
      break;
  }
}

}  // namespace

TransportKind ParseTransport(std::string_view name) {
  if (name == "local") return TransportKind::kLocal;
  if (name == "shm") return TransportKind::kShm;
  if (name == "loopback") return TransportKind::kLoopback;
  if (name == "udp") return TransportKind::kUdp;
  throw TransportError("unknown transport '" + std::string(name) +
                       "' (expected local, shm, loopback or udp)");
}

std::string_view TransportName(TransportKind kind) {
  switch (kind) {
    case TransportKind::kLocal: return "local";
    case TransportKind::kShm: return "shm";
    case TransportKind::kLoopback: return "loopback";
    case TransportKind::kUdp: return "udp";
  }
  return "local";
}

// ---------------------------------------------------------------------------------------------

namespace {
class WindowMetric final : public LatencyMetric {
 public:
  explicit WindowMetric(std::string name) : name_(std::move(name)) {}
  void Record(double latency_us) override {
    std::lock_guard<std::mutex> lock(mutex_);
    window_.Add(RealtimeNs(), latency_us);
    ++total_;
  }
  telemetry::MetricSnapshot Snapshot() {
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
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::mutex mutex_;           // the window and the total
  std::mutex snapshot_mutex_;  // scratch_
  telemetry::LatencyWindow window_;
  std::uint64_t total_ = 0;
  std::vector<double> scratch_;
};
}  // namespace

struct Node::Impl {
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  std::mutex entities_mutex;  // topics and types
  std::map<std::string, dds::Topic*> topics;
  std::map<std::string, dds::TypeSupport> types;

  std::mutex registry_mutex;
  std::vector<std::unique_ptr<WindowMetric>> metrics;
  std::vector<detail::WriterCore*> writers;
  std::vector<detail::ReaderCore*> readers;
  std::int64_t last_report_mono_ns = 0;
  std::string lifecycle;  // under registry_mutex
  // Fast DDS data sharing (samples handed over in shared memory, bypassing every transport) is
  // kept only with the same-host transports (local, shm). With udp or loopback, or when an XML
  // participant profile chooses the transports (the multi-host rigs), the data takes the
  // transport that was chosen: a cut network link then cuts the data too, as it would between
  // real hosts, instead of two processes of one machine still trading samples in /dev/shm.
  bool data_sharing = true;

  ~Impl() {
    if (participant != nullptr) {
      participant->delete_contained_entities();
      dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
    }
  }

  dds::Topic* TopicFor(const std::string& name, const std::string& type_name,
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
};

namespace detail {
namespace {

// Per-instance gap accounting, fixed capacity (no allocation on the data path).
class InstanceDeadlines {
 public:
  static constexpr int kMaxInstances = 16;
  void set_period_ns(std::int64_t period) {
    period_ns_ = period;
    for (auto& slot : slots_) slot.counter.set_period_ns(period);
  }
  void OnSample(const InstanceHandle_t& handle, std::int64_t now_ns) {
    Slot* slot = Find(handle);
    if (slot == nullptr) return;
    slot->counter.OnSample(now_ns);
  }
  void Disarm(const InstanceHandle_t& handle, std::int64_t now_ns) {
    for (auto& slot : slots_) {
      if (slot.used && slot.handle == handle) slot.counter.Disarm(now_ns);
    }
  }
  void DisarmAll(std::int64_t now_ns) {
    for (auto& slot : slots_) {
      if (slot.used) slot.counter.Disarm(now_ns);
    }
  }
  std::uint64_t Total(std::int64_t now_ns) const {
    std::uint64_t total = retired_;
    for (const auto& slot : slots_) {
      if (slot.used) total += slot.counter.Total(now_ns);
    }
    return total;
  }

 private:
  struct Slot {
    InstanceHandle_t handle;
    telemetry::DeadlineCounter counter{0};
    bool used = false;
  };
  Slot* Find(const InstanceHandle_t& handle) {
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

  std::array<Slot, kMaxInstances> slots_{};
  std::int64_t period_ns_ = 0;
  std::uint64_t retired_ = 0;
};

// Registers a core with the node's health registry for its lifetime.
template <class Core>
void Register(Node::Impl& impl, Core* core, bool report, std::vector<Core*> Node::Impl::*list) {
  if (!report) return;
  std::lock_guard<std::mutex> lock(impl.registry_mutex);
  (impl.*list).push_back(core);
}
template <class Core>
void Unregister(Node::Impl& impl, Core* core, std::vector<Core*> Node::Impl::*list) {
  std::lock_guard<std::mutex> lock(impl.registry_mutex);
  auto& vec = impl.*list;
  vec.erase(std::remove(vec.begin(), vec.end(), core), vec.end());
}

// The QoS of a new endpoint on `topic_name`: the table's or the caller's, checked.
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

class DdsWriterCore final : public WriterCore, public dds::DataWriterListener {
 public:
  DdsWriterCore(std::shared_ptr<Node::Impl> impl, std::string source_id, std::string topic_name,
                const std::string& type_name, const std::function<void*()>& make_type_support,
                TypeOps ops, const EndpointOptions& options)
      : impl_(std::move(impl)), source_id_(std::move(source_id)), ops_(std::move(ops)),
        report_(options.report_health) {
    dds::Topic* topic = impl_->TopicFor(topic_name, type_name, make_type_support);
    qos_ = EndpointQos(topic_name, options);
    dds::DataWriterQos wqos = ToWriterQos(qos_);
    if (impl_->publisher->get_datawriter_qos_from_profile(topic_name, wqos) ==
        ReturnCode_t::RETCODE_OK) {
      qos_ = FromWriterQos(topic_name, wqos, qos_);  // an XML profile named after the topic
    }
    if (!impl_->data_sharing) wqos.data_sharing().off();
    {
      std::lock_guard<std::mutex> lock(impl_->entities_mutex);
      type_ = impl_->types.at(type_name);
    }
    keyed_ = type_->m_isGetKeyDefined;
    deadlines_.set_period_ns(static_cast<std::int64_t>(qos_.deadline_ms * 1e6));
    // Every writer gets its own listener with every status: 2.9.1 calls the writer's listener on
    // an offered deadline miss regardless of the mask.
    writer_ = impl_->publisher->create_datawriter(topic, wqos, this, dds::StatusMask::all());
    if (writer_ == nullptr) throw TransportError("cannot create writer on '" + topic_name + "'");
    rate_.Start(MonotonicNs());
    Register(*impl_, static_cast<WriterCore*>(this), report_, &Node::Impl::writers);
  }

  ~DdsWriterCore() override {
    Unregister(*impl_, static_cast<WriterCore*>(this), &Node::Impl::writers);
    if (writer_ != nullptr) {
      writer_->set_listener(nullptr);
      for (auto& [handle, sample] : instances_) {
        writer_->unregister_instance(sample, handle);
        ops_.destroy(sample);
      }
      impl_->publisher->delete_datawriter(writer_);
    }
  }

  bool Write(void* sample, std::int64_t origin_time_ns) override {
    msg::Header& header = ops_.header(sample);
    const std::int64_t now_real = RealtimeNs();
    const std::int64_t now_mono = MonotonicNs();
    if (header.source_id() != source_id_) header.source_id(source_id_);
    InstanceHandle_t handle;
    std::lock_guard<std::mutex> lock(mutex_);
    header.sequence_number(++sequence_);
    header.source_time_ns(now_real);
    header.origin_time_ns(origin_time_ns != 0 ? origin_time_ns : now_real);
    if (keyed_) {
      type_.get_key(sample, &handle);
      TrackInstance(handle, sample);
    }
    deadlines_.OnSample(handle, now_mono);
    rate_.Count();
    return writer_->write(sample);
  }

  void AssertLiveliness() override { writer_->assert_liveliness(); }

  std::uint32_t matched() const override { return matched_.load(); }
  bool WaitForMatched(std::uint32_t count, std::chrono::milliseconds timeout) override {
    return WaitUntil([&] { return matched_.load() >= count; }, timeout);
  }
  const TopicQos& qos() const override { return qos_; }

  EndpointSnapshot Snapshot(std::int64_t mono_ns, double /*interval_s*/) override {
    std::lock_guard<std::mutex> lock(mutex_);
    EndpointSnapshot snap;
    snap.topic = qos_.topic;
    snap.role = EndpointRole::kWriter;
    snap.deadline_ms = qos_.deadline_ms;
    snap.rate_hz = rate_.Sample(mono_ns);
    snap.samples_total = rate_.total();
    snap.deadline_missed_total = deadlines_.Total(mono_ns);
    snap.deadline_missed_last_s =
        static_cast<std::uint32_t>(snap.deadline_missed_total - last_reported_missed_);
    last_reported_missed_ = snap.deadline_missed_total;
    snap.dds_deadline_missed_total = dds_missed_.load();
    snap.matched = matched_.load();
    snap.liveliness_lost_total = liveliness_lost_.load();
    return snap;
  }

  // DataWriterListener (DDS threads).
  void on_publication_matched(dds::DataWriter*,
                              const dds::PublicationMatchedStatus& status) override {
    matched_.store(static_cast<std::uint32_t>(std::max(0, status.current_count)));
  }
  void on_offered_deadline_missed(dds::DataWriter*,
                                  const dds::OfferedDeadlineMissedStatus& status) override {
    dds_missed_.store(static_cast<std::uint64_t>(status.total_count));
  }
  void on_liveliness_lost(dds::DataWriter*, const dds::LivelinessLostStatus& status) override {
    liveliness_lost_.store(static_cast<std::uint32_t>(status.total_count));
  }

 private:
  void TrackInstance(const InstanceHandle_t& handle, const void* sample) {
    for (const auto& entry : instances_) {
      if (entry.first == handle) return;
    }
    void* copy = ops_.create();
    ops_.copy(copy, sample);
    instances_.emplace_back(handle, copy);  // once per new key, not per sample
  }

  std::shared_ptr<Node::Impl> impl_;
  std::string source_id_;
  TypeOps ops_;
  bool report_;
  TopicQos qos_;
  bool keyed_ = false;
  dds::TypeSupport type_;
  dds::DataWriter* writer_ = nullptr;

  std::mutex mutex_;
  std::uint64_t sequence_ = 0;
  InstanceDeadlines deadlines_;
  telemetry::RateMeter rate_;
  std::uint64_t last_reported_missed_ = 0;
  std::vector<std::pair<InstanceHandle_t, void*>> instances_;

  std::atomic<std::uint32_t> matched_{0};
  std::atomic<std::uint64_t> dds_missed_{0};
  std::atomic<std::uint32_t> liveliness_lost_{0};
};

class DdsReaderCore final : public ReaderCore, public dds::DataReaderListener {
 public:
  DdsReaderCore(std::shared_ptr<Node::Impl> impl, std::string topic_name,
                const std::string& type_name, const std::function<void*()>& make_type_support,
                TypeOps ops, std::function<void(const void*, const ReceiveInfo&)> on_data,
                const EndpointOptions& options)
      : impl_(std::move(impl)), ops_(std::move(ops)), on_data_(std::move(on_data)),
        report_(options.report_health) {
    dds::Topic* topic = impl_->TopicFor(topic_name, type_name, make_type_support);
    qos_ = EndpointQos(topic_name, options);
    dds::DataReaderQos rqos = ToReaderQos(qos_);
    if (impl_->subscriber->get_datareader_qos_from_profile(topic_name, rqos) ==
        ReturnCode_t::RETCODE_OK) {
      qos_ = FromReaderQos(topic_name, rqos, qos_);
    }
    if (!impl_->data_sharing) rqos.data_sharing().off();
    deadlines_.set_period_ns(static_cast<std::int64_t>(qos_.deadline_ms * 1e6));
    sample_ = ops_.create();
    rate_.Start(MonotonicNs());
    Register(*impl_, static_cast<ReaderCore*>(this), report_, &Node::Impl::readers);
    reader_ = impl_->subscriber->create_datareader(topic, rqos, this, dds::StatusMask::all());
    if (reader_ == nullptr) {
      Unregister(*impl_, static_cast<ReaderCore*>(this), &Node::Impl::readers);
      ops_.destroy(sample_);
      throw TransportError("cannot create reader on '" + topic_name + "'");
    }
  }

  ~DdsReaderCore() override {
    Unregister(*impl_, static_cast<ReaderCore*>(this), &Node::Impl::readers);
    if (reader_ != nullptr) {
      reader_->set_listener(nullptr);
      impl_->subscriber->delete_datareader(reader_);
    }
    ops_.destroy(sample_);
  }

  std::uint32_t matched() const override { return matched_.load(); }
  std::uint32_t alive_writers() const override { return alive_.load(); }
  bool WaitForMatched(std::uint32_t count, std::chrono::milliseconds timeout) override {
    return WaitUntil([&] { return matched_.load() >= count; }, timeout);
  }
  const TopicQos& qos() const override { return qos_; }
  void SetLivelinessCallback(std::function<void(std::uint64_t, bool)> callback) override {
    std::lock_guard<std::mutex> lock(mutex_);
    on_liveliness_ = std::move(callback);
  }

  EndpointSnapshot Snapshot(std::int64_t mono_ns, double /*interval_s*/) override {
    // Only the copy of the window happens under the data mutex; the percentiles are computed
    // after, so a sample arriving during a report waits microseconds, not a sort.
    std::unique_lock<std::mutex> lock(mutex_);
    EndpointSnapshot snap;
    snap.topic = qos_.topic;
    snap.role = EndpointRole::kReader;
    snap.deadline_ms = qos_.deadline_ms;
    snap.rate_hz = rate_.Sample(mono_ns);
    snap.samples_total = rate_.total();
    const std::int64_t now_real = RealtimeNs();
    hop_.Collect(now_real, hop_scratch_);
    chain_.Collect(now_real, chain_scratch_);
    snap.deadline_missed_total = deadlines_.Total(mono_ns);
    snap.deadline_missed_last_s =
        static_cast<std::uint32_t>(snap.deadline_missed_total - last_reported_missed_);
    last_reported_missed_ = snap.deadline_missed_total;
    snap.dds_deadline_missed_total = dds_missed_;
    snap.samples_lost_total = sequences_.lost_total();
    snap.matched = matched_.load();
    snap.alive_writers = alive_.load();
    snap.liveliness_lost_total = liveliness_lost_;
    lock.unlock();
    const auto hop = telemetry::Summarize(hop_scratch_);
    snap.latency_p50_us = hop.p50_us;
    snap.latency_p99_us = hop.p99_us;
    snap.latency_max_us = hop.max_us;
    const auto chain = telemetry::Summarize(chain_scratch_);
    snap.chain_latency_p50_us = chain.p50_us;
    snap.chain_latency_p99_us = chain.p99_us;
    snap.chain_latency_max_us = chain.max_us;
    return snap;
  }

  // DataReaderListener (DDS threads).
  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    while (reader->take_next_sample(sample_, &info) == ReturnCode_t::RETCODE_OK) {
      const std::int64_t now_mono = MonotonicNs();
      if (!info.valid_data) {
        // An instance was unregistered or disposed: its silence from now on is not a miss.
        std::lock_guard<std::mutex> lock(mutex_);
        deadlines_.Disarm(info.instance_handle, now_mono);
        continue;
      }
      const std::int64_t now_real = RealtimeNs();
      const msg::Header& header = ops_.header(sample_);
      ReceiveInfo receive;
      receive.receive_time_ns = now_real;
      receive.latency_us = static_cast<double>(now_real - header.source_time_ns()) / 1e3;
      receive.chain_latency_us = static_cast<double>(now_real - header.origin_time_ns()) / 1e3;
      receive.publication_id = HandleId(info.publication_handle);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        receive.lost_before = sequences_.Observe(receive.publication_id, header.sequence_number());
        hop_.Add(now_real, receive.latency_us);
        chain_.Add(now_real, receive.chain_latency_us);
        deadlines_.OnSample(info.instance_handle, now_mono);
        rate_.Count();
      }
      on_data_(sample_, receive);
    }
  }
  void on_subscription_matched(dds::DataReader*,
                               const dds::SubscriptionMatchedStatus& status) override {
    matched_.store(static_cast<std::uint32_t>(std::max(0, status.current_count)));
    if (status.current_count_change < 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      sequences_.Forget(HandleId(status.last_publication_handle));
      if (status.current_count == 0) deadlines_.DisarmAll(MonotonicNs());
    }
  }
  void on_requested_deadline_missed(dds::DataReader*,
                                    const dds::RequestedDeadlineMissedStatus& status) override {
    // Gated on liveliness: 2.9.1 keeps firing these after the writer is gone.
    if (alive_.load() > 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      dds_missed_ += static_cast<std::uint64_t>(status.total_count_change);
    }
  }
  void on_liveliness_changed(dds::DataReader*,
                             const dds::LivelinessChangedStatus& status) override {
    alive_.store(static_cast<std::uint32_t>(std::max(0, status.alive_count)));
    std::function<void(std::uint64_t, bool)> callback;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (status.not_alive_count_change > 0) {
        liveliness_lost_ += static_cast<std::uint32_t>(status.not_alive_count_change);
      }
      if (status.alive_count == 0) deadlines_.DisarmAll(MonotonicNs());
      callback = on_liveliness_;
    }
    if (callback) {
      const bool alive = status.alive_count_change > 0;
      callback(HandleId(status.last_publication_handle), alive);
    }
  }

 private:
  std::shared_ptr<Node::Impl> impl_;
  TypeOps ops_;
  std::function<void(const void*, const ReceiveInfo&)> on_data_;
  bool report_;
  TopicQos qos_;
  dds::DataReader* reader_ = nullptr;
  void* sample_ = nullptr;

  std::mutex mutex_;
  telemetry::LatencyWindow hop_;
  telemetry::LatencyWindow chain_;
  std::vector<double> hop_scratch_;    // used by the (single) health thread only
  std::vector<double> chain_scratch_;
  telemetry::SequenceTracker sequences_;
  InstanceDeadlines deadlines_;
  telemetry::RateMeter rate_;
  std::uint64_t last_reported_missed_ = 0;
  std::uint64_t dds_missed_ = 0;
  std::uint32_t liveliness_lost_ = 0;
  std::function<void(std::uint64_t, bool)> on_liveliness_;

  std::atomic<std::uint32_t> matched_{0};
  std::atomic<std::uint32_t> alive_{0};
};

}  // namespace
}  // namespace detail

// ---------------------------------------------------------------------------------------------
// Health reporter: one thread per node; asserts the health writer's liveliness at the topic's
// assert rate and publishes the figures of every endpoint once per period.

struct HealthReporter {
  Node* node = nullptr;
  std::unique_ptr<detail::WriterCore> writer;
  std::thread thread;
  std::mutex mutex;
  std::condition_variable wake;
  bool stop = false;
  std::chrono::milliseconds period{1000};
  std::int64_t start_mono_ns = 0;

  void Run();
  void Publish(std::int64_t mono_ns);
};

void HealthReporter::Publish(std::int64_t mono_ns) {
  telemetry::ProcessHealth report;
  report.process = node->name();
  char host[64] = {0};
  gethostname(host, sizeof(host) - 1);
  report.host = host;
  report.pid = getpid();
  report.uptime_s = static_cast<double>(mono_ns - start_mono_ns) / 1e9;
  report.report_interval_s = static_cast<double>(period.count()) / 1000.0;
  report.endpoints = node->Snapshot();
  report.metrics = node->MetricSnapshots();
  report.lifecycle = node->Lifecycle();
  msg::Health health;
  ToHealthMsg(report, health);
  writer->Write(&health, 0);
}

void HealthReporter::Run() {
  const double assert_hz = std::max(1.0, writer->qos().liveliness_assert_hz);
  const auto assert_period = std::chrono::microseconds(static_cast<std::int64_t>(1e6 / assert_hz));
  auto next_report = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mutex);
  while (!stop) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= next_report) {
      lock.unlock();
      Publish(MonotonicNs());
      lock.lock();
      next_report += period;
      if (next_report < now) next_report = now + period;
    } else {
      lock.unlock();
      writer->AssertLiveliness();
      lock.lock();
    }
    wake.wait_until(lock, std::min(next_report, std::chrono::steady_clock::now() + assert_period),
                    [&] { return stop; });
  }
}

// ---------------------------------------------------------------------------------------------

Node::Node(NodeOptions options) : name_(std::move(options.name)) {
  if (name_.empty()) throw TransportError("node name is empty");
  RouteFastDdsLog();
  if (name_.size() > 63) throw TransportError("node name '" + name_ + "' is longer than 63");
  domain_id_ = ResolveDomain(options.domain_id);
  transport_ = ParseTransport(options.transport.empty() ? EnvOr("TENTACLE_TRANSPORT", "local")
                                                        : options.transport);
  LoadProfiles(options.profiles_file);

  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos pqos = factory->get_default_participant_qos();
  // A participant profile named after the process, or "tentacle", takes the transport from XML.
  bool transport_from_profile = true;
  if (factory->get_participant_qos_from_profile(name_, pqos) != ReturnCode_t::RETCODE_OK &&
      factory->get_participant_qos_from_profile("tentacle", pqos) != ReturnCode_t::RETCODE_OK) {
    pqos = factory->get_default_participant_qos();
    ApplyTransport(pqos, transport_);
    transport_from_profile = false;
  }
  pqos.name(name_);

  impl_ = std::make_shared<Impl>();
  impl_->data_sharing = !transport_from_profile && (transport_ == TransportKind::kLocal ||
                                                    transport_ == TransportKind::kShm);
  impl_->participant = factory->create_participant(static_cast<dds::DomainId_t>(domain_id_), pqos);
  if (impl_->participant == nullptr) {
    throw TransportError("cannot create a participant on domain " + std::to_string(domain_id_) +
                         " with transport '" + std::string(TransportName(transport_)) + "'");
  }
  impl_->publisher = impl_->participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  impl_->subscriber = impl_->participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (impl_->publisher == nullptr || impl_->subscriber == nullptr) {
    throw TransportError("cannot create publisher/subscriber");
  }
  impl_->last_report_mono_ns = MonotonicNs();

  if (options.publish_health) {
    auto reporter = std::make_unique<HealthReporter>();
    reporter->node = this;
    reporter->period = options.health_period;
    reporter->start_mono_ns = MonotonicNs();
    EndpointOptions health_options;
    health_options.report_health = false;
    reporter->writer = MakeWriterCore(
        topic::kHealth, msg::HealthPubSubType().getName(),
        [] { return static_cast<void*>(new msg::HealthPubSubType()); },
        detail::TypeOps{[] { return static_cast<void*>(new msg::Health()); },
                        [](void* p) { delete static_cast<msg::Health*>(p); },
                        [](void* d, const void* s) {
                          *static_cast<msg::Health*>(d) = *static_cast<const msg::Health*>(s);
                        },
                        [](void* p) -> msg::Header& { return static_cast<msg::Health*>(p)->header(); }},
        health_options);
    HealthReporter* raw = reporter.get();
    reporter_ = std::move(reporter);
    raw->thread = std::thread([raw] { raw->Run(); });
  }
}

Node::~Node() {
  std::unique_ptr<HealthReporter> reporter = std::move(reporter_);
  if (reporter) {
    {
      std::lock_guard<std::mutex> lock(reporter->mutex);
      reporter->stop = true;
    }
    reporter->wake.notify_all();
    if (reporter->thread.joinable()) reporter->thread.join();
    reporter->writer.reset();  // unregisters the health instance
  }
  // Endpoints still alive keep the participant (Impl) alive until they are destroyed.
}

std::vector<EndpointSnapshot> Node::Snapshot() {
  const std::int64_t now = MonotonicNs();
  std::lock_guard<std::mutex> lock(impl_->registry_mutex);
  const double interval_s = static_cast<double>(now - impl_->last_report_mono_ns) / 1e9;
  impl_->last_report_mono_ns = now;
  std::vector<EndpointSnapshot> snaps;
  snaps.reserve(impl_->writers.size() + impl_->readers.size());
  for (auto* writer : impl_->writers) snaps.push_back(writer->Snapshot(now, interval_s));
  for (auto* reader : impl_->readers) snaps.push_back(reader->Snapshot(now, interval_s));
  return snaps;
}

LatencyMetric& Node::Metric(const std::string& name) {
  std::lock_guard<std::mutex> lock(impl_->registry_mutex);
  for (auto& metric : impl_->metrics) {
    if (metric->name() == name) return *metric;
  }
  impl_->metrics.push_back(std::make_unique<WindowMetric>(name));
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
  std::vector<WindowMetric*> metrics;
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
  return std::make_unique<detail::DdsWriterCore>(impl_, name_, std::string(topic), type_name,
                                                 make_type_support, std::move(ops), options);
}

std::unique_ptr<detail::ReaderCore> Node::MakeReaderCore(
    std::string_view topic, const std::string& type_name, std::function<void*()> make_type_support,
    detail::TypeOps ops, std::function<void(const void*, const ReceiveInfo&)> on_data,
    const EndpointOptions& options) {
  return std::make_unique<detail::DdsReaderCore>(impl_, std::string(topic), type_name,
                                                 make_type_support, std::move(ops),
                                                 std::move(on_data), options);
}

}  // namespace tentacle::transport
