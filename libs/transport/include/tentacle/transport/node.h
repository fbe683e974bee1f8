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
#include <mutex>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "tentacle/telemetry/endpoint_stats.h"
#include "tentacle/transport/qos_table.h"

namespace tentacle::msg {
class Header;
}

namespace tentacle::transport {

using telemetry::EndpointRole;
using telemetry::EndpointSnapshot;
using telemetry::ReceiveInfo;

/// Any failure to set up the transport; the message names what was wrong.
class TransportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// kLocal: shared memory for data plus UDP restricted to 127.0.0.1 (the default: one machine).
/// kShm: shared memory only. kLoopback: UDP on 127.0.0.1 only. kUdp: UDP on every interface plus
/// shared memory (several machines; peers usually come from an XML profile).
enum class TransportKind { kLocal, kShm, kLoopback, kUdp };

/// Parses "local", "shm", "loopback" or "udp"; throws TransportError naming the bad value.
TransportKind ParseTransport(std::string_view name);
std::string_view TransportName(TransportKind kind);

struct NodeOptions {
  std::string name;                ///< process name; also every sample's source_id
  int domain_id = -1;              ///< -1: TENTACLE_DOMAIN from the environment, else 0
  /// Empty: TENTACLE_TRANSPORT from the environment, else "local".
  std::string transport;
  /// Fast DDS XML profiles. Empty: FASTRTPS_DEFAULT_PROFILES_FILE from the environment, if set.
  std::string profiles_file;
  bool publish_health = true;
  std::chrono::milliseconds health_period{1000};
};

class Node;
struct HealthReporter;

namespace detail {

/// Type-erased hooks the typed Writer/Reader give the core.
struct TypeOps {
  std::function<void*()> create;                          // new sample
  std::function<void(void*)> destroy;                     // delete sample
  std::function<void(void*, const void*)> copy;           // *dst = *src
  std::function<msg::Header&(void*)> header;              // sample's header
};

class WriterCore;
class ReaderCore;

}  // namespace detail

/// Options for one endpoint; by default the QoS comes from the table (or an XML profile named
/// after the topic).
struct EndpointOptions {
  bool use_table = true;
  TopicQos qos;           ///< used when use_table is false
  bool report_health = true;
};

/// A latency the service measures itself, reported with the endpoints in every health sample
/// (same 2 s window). Record() is thread-safe and allocates nothing.
class LatencyMetric {
 public:
  virtual ~LatencyMetric() = default;
  virtual void Record(double latency_us) = 0;
};

template <class T>
class Writer;
template <class T>
class Reader;

class Node {
 public:
  explicit Node(NodeOptions options);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  const std::string& name() const { return name_; }
  int domain_id() const { return domain_id_; }
  TransportKind transport() const { return transport_; }

  template <class T>
  std::unique_ptr<Writer<T>> CreateWriter(std::string_view topic, EndpointOptions options = {});
  template <class T>
  std::unique_ptr<Reader<T>> CreateReader(std::string_view topic,
                                          std::function<void(const T&, const ReceiveInfo&)> on_data,
                                          EndpointOptions options = {});

  /// Figures of every endpoint that reports health, as the next health sample will carry them.
  std::vector<EndpointSnapshot> Snapshot();

  /// The lifecycle state of a hardware service ("UNCONNECTED", "ACTIVE", ...), carried by every
  /// health sample from the next one on and shown by the monitor. Thread-safe.
  void SetLifecycle(const std::string& state);
  std::string Lifecycle();

  /// A named latency metric owned by the node (the same name returns the same metric).
  LatencyMetric& Metric(const std::string& name);
  std::vector<telemetry::MetricSnapshot> MetricSnapshots();

  // Implementation interface for Writer/Reader.
  struct Impl;
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<detail::WriterCore> MakeWriterCore(std::string_view topic,
                                                     const std::string& type_name,
                                                     std::function<void*()> make_type_support,
                                                     detail::TypeOps ops,
                                                     const EndpointOptions& options);
  std::unique_ptr<detail::ReaderCore> MakeReaderCore(
      std::string_view topic, const std::string& type_name,
      std::function<void*()> make_type_support, detail::TypeOps ops,
      std::function<void(const void*, const ReceiveInfo&)> on_data,
      const EndpointOptions& options);

  std::string name_;
  int domain_id_ = 0;
  TransportKind transport_ = TransportKind::kLocal;
  std::shared_ptr<Impl> impl_;
  std::unique_ptr<HealthReporter> reporter_;
};

}  // namespace tentacle::transport
