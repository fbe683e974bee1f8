// A Tentacle process's presence on the DDS domain: one participant, its typed writers and
// readers, and the health reporter that publishes their figures at 1 Hz.
//
// Lifecycle: construct (loads XML profiles, fails loudly on a bad one) -> create writers and
// readers -> run -> destroy writers and readers -> destroy the node. Destruction unregisters
// instances, then deletes entities in order.
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "tentacle/telemetry/endpoint_stats.h"
#include "tentacle/transport/domain.h"
#include "tentacle/transport/endpoint.h"
#include "tentacle/transport/msg_traits.h"  // generated from idl/ at build time
#include "tentacle/transport/qos_table.h"
#include "tentacle/transport/raw.h"
#include "tentacle/transport/writer.h"

namespace tentacle::transport {

using telemetry::EndpointRole;
using telemetry::EndpointSnapshot;
using telemetry::ReceiveInfo;

struct NodeOptions {
  std::string name;    ///< process name; also every sample's source_id
  int domain_id = -1;  ///< -1: TENTACLE_DOMAIN from the environment, else 0
  /// Empty: TENTACLE_TRANSPORT from the environment, else "local".
  std::string transport;
  /// Fast DDS XML profiles. Empty: FASTRTPS_DEFAULT_PROFILES_FILE from the environment, if set.
  std::string profiles_file;
  bool publish_health = true;
  std::chrono::milliseconds health_period{1000};
  /// DDS Security (docs/security.md): a folder made by `tentaclectl security init`. Empty:
  /// TENTACLE_SECURITY from the environment, else none (an unsecured participant). Every file
  /// is checked before the participant is made; a bad one is a TransportError naming it.
  std::string security_dir;
  /// The identity in that folder. Empty: TENTACLE_SECURITY_IDENTITY, else the node name.
  std::string security_identity;
};

/// Options for one endpoint; by default the QoS comes from the table (or an XML profile named
/// after the topic).
struct EndpointOptions {
  bool use_table = true;
  TopicQos qos;  ///< used when use_table is false
  bool report_health = true;
  /// Same-host delivery through Fast DDS data sharing when the transport allows it. Off: through
  /// the participant's shared-memory port, so that a reader that takes its deliveries late is
  /// bounded by that port's queue (8 192 messages), not by the writer's history.
  bool data_sharing = true;
};

/// Options of a reader that watches the rig without ever slowing it (the recorder, the live
/// view): the table's depth, but best effort, volatile, no data sharing, automatic liveliness
/// without a lease and no deadline, on any topic (node.cc says why each).
EndpointOptions ObserverReaderOptions(std::string_view topic);

/// A reader of serialized samples (raw.h); the same wrapper as a typed reader.
using RawReader = Reader<SerializedSample>;

/// A latency the service measures itself, reported with the endpoints in every health sample
/// (same 2 s window). Record() is thread-safe and allocates nothing.
class LatencyMetric {
 public:
  virtual ~LatencyMetric() = default;
  virtual void Record(double latency_us) = 0;
};

namespace detail {
class HealthReporter;
}

class Node {
 public:
  explicit Node(NodeOptions options);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  const std::string& name() const { return name_; }
  int domain_id() const { return domain_id_; }
  /// True when the participant runs DDS Security (NodeOptions::security_dir).
  bool secured() const { return secured_; }
  TransportKind transport() const { return transport_; }

  /// A writer of `topic`; T is any IDL type with a Header (msg_traits.h lists them).
  template <class T>
  std::unique_ptr<Writer<T>> CreateWriter(std::string_view topic, EndpointOptions options = {});
  /// A reader of `topic`; `on_data` runs on a DDS thread for every sample.
  template <class T>
  std::unique_ptr<Reader<T>> CreateReader(std::string_view topic,
                                          std::function<void(const T&, const ReceiveInfo&)> on_data,
                                          EndpointOptions options = {});

  /// A raw reader of `topic` (any topic of the catalog, tentacle/msg/topic_catalog.h): `on_data`
  /// runs on a DDS thread for every sample with its payload as received. Throws TransportError
  /// for a topic the catalog does not know. Allocation-free per sample within the type's bound.
  std::unique_ptr<RawReader> CreateRawReader(
      std::string_view topic,
      std::function<void(const SerializedSample&, const ReceiveInfo&)> on_data,
      EndpointOptions options = {});
  /// A raw writer of `topic` (raw.h), with the topic's QoS; TransportError for an unknown topic.
  std::unique_ptr<RawWriter> CreateRawWriter(std::string_view topic, EndpointOptions options = {});

  /// Figures of every endpoint that reports health, as the next health sample will carry them.
  std::vector<EndpointSnapshot> Snapshot();

  /// The lifecycle state of a hardware service ("UNCONNECTED", "ACTIVE", ...), carried by every
  /// health sample from the next one on and shown by the monitor. Thread-safe.
  void SetLifecycle(const std::string& state);
  std::string Lifecycle();

  /// A named latency metric owned by the node (the same name returns the same metric).
  LatencyMetric& Metric(const std::string& name);
  std::vector<telemetry::MetricSnapshot> MetricSnapshots();

  /// The participant and the endpoint registry (src/node_impl.h), shared with the endpoint
  /// cores, which keep it alive until the last of them is destroyed.
  struct Impl;

 private:
  std::unique_ptr<detail::WriterCore> MakeWriterCore(std::string_view topic,
                                                     const std::string& type_name,
                                                     std::function<void*()> make_type_support,
                                                     detail::TypeOps ops,
                                                     const EndpointOptions& options);
  std::unique_ptr<detail::ReaderCore> MakeReaderCore(
      std::string_view topic, const std::string& type_name,
      std::function<void*()> make_type_support, detail::TypeOps ops,
      std::function<void(const void*, const ReceiveInfo&)> on_data, const EndpointOptions& options);

  std::string name_;
  int domain_id_ = 0;
  TransportKind transport_ = TransportKind::kLocal;
  bool secured_ = false;
  std::shared_ptr<Impl> impl_;
  std::unique_ptr<detail::HealthReporter> reporter_;
};

namespace detail {
/// A new generated type support of T, its type objects registered first (so that discovery
/// announces the type to generic DDS tools).
template <class T>
void* NewTypeSupport() {
  MsgTraits<T>::RegisterTypeObjects();
  return new typename MsgTraits<T>::PubSubType();
}
}  // namespace detail

template <class T>
std::unique_ptr<Writer<T>> Node::CreateWriter(std::string_view topic, EndpointOptions options) {
  using PubSub = typename MsgTraits<T>::PubSubType;
  auto core = MakeWriterCore(topic, PubSub().getName(), &detail::NewTypeSupport<T>,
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
  auto core = MakeReaderCore(topic, PubSub().getName(), &detail::NewTypeSupport<T>,
                             detail::OpsFor<T>(), std::move(erased), options);
  return std::make_unique<Reader<T>>(std::move(core));
}

}  // namespace tentacle::transport
