// Participant setup: domain and transport resolution, Fast DDS's log, XML profiles, and the
// transports of each TransportKind (participant.h says why they are shared).
#include "tentacle/transport/participant.h"

#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <memory>
#include <mutex>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>

#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include "tentacle/security/folder.h"
#include "tentacle/transport/shared_memory.h"

namespace tentacle::transport {

namespace dds = eprosima::fastdds::dds;

namespace {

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

std::string EnvOr(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return (value != nullptr && *value != '\0') ? std::string(value) : fallback;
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
    case TransportKind::kLocal:
      return "local";
    case TransportKind::kShm:
      return "shm";
    case TransportKind::kLoopback:
      return "loopback";
    case TransportKind::kUdp:
      return "udp";
  }
  return "local";
}

int ResolveDomain(int requested) {
  if (requested >= 0) {
    if (requested > 232)
      throw TransportError("domain id " + std::to_string(requested) + " is out of range 0..232");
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

TransportKind ResolveTransport(std::string_view requested) {
  return ParseTransport(requested.empty() ? EnvOr("TENTACLE_TRANSPORT", "local")
                                          : std::string(requested));
}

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

namespace {

// Frees the segments of dead processes in `dir`, then says whether one more participant's shared
// memory fits with room for one more after it (processes of a rig start a few ms apart); when it
// does not, a warning (kLocal, kUdp: UDP only) or a TransportError (kShm) names the directory
// and its free room, instead of a SIGBUS when a page of the segment finds the tmpfs full.
bool SharedMemoryFits(TransportKind kind, const std::string& dir) {
  const DeadSegments dead = RemoveDeadSegments(dir);
  if (dead.removed > 0) {
    spdlog::info(
        "removed {} shared-memory segment(s) of dead Fast DDS processes from {} ({:.1f} MB)",
        dead.removed, dir, static_cast<double>(dead.bytes) / 1e6);
  }
  const std::int64_t free_bytes = SharedMemoryFree(dir);
  const auto need = static_cast<std::int64_t>(2 * kSharedMemoryPerParticipant);
  if (free_bytes >= need) return true;
  const std::string room =
      free_bytes < 0
          ? dir + " cannot be read"
          : fmt::format(
                "{} has {:.1f} MB free, less than the {:.0f} MB one participant's "
                "shared memory needs with room for the next",
                dir, static_cast<double>(free_bytes) / 1e6, static_cast<double>(need) / 1e6);
  if (kind == TransportKind::kShm) {
    throw TransportError("transport 'shm': " + room +
                         "; free or enlarge it (mount -o remount,size=256m " + dir +
                         "; docker run --shm-size=256m), or use --transport loopback");
  }
  spdlog::warn(
      "{}: this process talks over UDP only (the same topics, higher latency); free or "
      "enlarge it (mount -o remount,size=256m {}; docker run --shm-size=256m)",
      room, dir);
  return false;
}

}  // namespace

TransportKind ApplyTransport(dds::DomainParticipantQos& qos, TransportKind kind,
                             const std::string& shm_dir) {
  using eprosima::fastdds::rtps::SharedMemTransportDescriptor;
  using eprosima::fastdds::rtps::UDPv4TransportDescriptor;
  auto& transport = qos.transport();
  auto shm = [] {
    auto descriptor = std::make_shared<SharedMemTransportDescriptor>();
    // The 512 KiB default recycles buffers still in use at 1 kHz with reliable history.
    descriptor->segment_size(4 * 1024 * 1024);
    // The capacity of the process's receive ports and, in 2.9, also the most buffers its segment
    // holds at once (SharedMemManager's max_allocations): with the default 512, a reader that
    // took its samples 250 ms late (the recorder on a busy machine, docs/recording.md) lost
    // those of every process publishing 2 000 samples/s. 8 192: 4 s of such a process, 1.6 s of
    // the whole rig at the recorder's port; ~0.5 MB per process.
    descriptor->port_queue_capacity(8192);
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
  if (kind != TransportKind::kLoopback && !SharedMemoryFits(kind, shm_dir)) {
    if (kind == TransportKind::kLocal) kind = TransportKind::kLoopback;
    if (kind == TransportKind::kUdp) {
      transport.use_builtin_transports = false;
      transport.user_transports.push_back(std::make_shared<UDPv4TransportDescriptor>());
      return kind;
    }
  }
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
  return kind;
}

dds::DomainParticipantQos NodeParticipantQos(const std::string& name, TransportKind* kind,
                                             bool* transport_from_profile) {
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos qos = factory->get_default_participant_qos();
  *transport_from_profile = true;
  if (factory->get_participant_qos_from_profile(name, qos) != ReturnCode_t::RETCODE_OK &&
      factory->get_participant_qos_from_profile("tentacle", qos) != ReturnCode_t::RETCODE_OK) {
    qos = factory->get_default_participant_qos();
    *kind = ApplyTransport(qos, *kind);
    *transport_from_profile = false;
  }
  qos.name(name);
  // Every endpoint announces its type's XTypes TypeInformation (node.cc, KeyGuardedType), and the
  // TypeLookup server hands the type objects to whoever asks: generic DDS tools (Fast DDS
  // Monitor, the DDS recorder) resolve our types from the wire without our IDL.
  qos.wire_protocol().builtin.typelookup_config.use_server = true;
  return qos;
}

SecuritySettings ResolveSecurity(const std::string& dir, const std::string& identity,
                                 const std::string& node_name) {
  SecuritySettings settings;
  settings.dir = dir;
  if (settings.dir.empty()) {
    if (const char* env = std::getenv("TENTACLE_SECURITY"); env != nullptr) settings.dir = env;
  }
  settings.identity = identity;
  if (settings.identity.empty()) {
    if (const char* env = std::getenv("TENTACLE_SECURITY_IDENTITY"); env != nullptr && *env) {
      settings.identity = env;
    }
  }
  if (settings.identity.empty()) settings.identity = node_name;
  return settings;
}

void ApplySecurity(dds::DomainParticipantQos& qos, const SecuritySettings& settings) {
  std::vector<std::pair<std::string, std::string>> properties;
  try {
    properties =
        security::ParticipantProperties(settings.dir, settings.identity, std::time(nullptr));
  } catch (const security::SecurityError& error) {
    throw TransportError("DDS Security: " + std::string(error.what()));
  }
  auto& list = qos.properties().properties();
  for (const auto& [name, value] : properties) list.emplace_back(name, value);
  // A participant's announcement (SPDP) is never protected, not even by a secured domain: the
  // name would tell any stranger on the network which processes of a prosthesis run where. The
  // process is named in its (encrypted) samples and health reports instead.
  qos.name("");
  spdlog::debug("DDS Security on: identity '{}' of {}", settings.identity, settings.dir);
}

}  // namespace tentacle::transport
