// Participant setup shared by every Node and by the benchmark's bare Fast DDS path
// (services/bench), so that both always run on identical transports: Fast DDS's log routed
// through spdlog, the XML profiles loaded and checked, and the participant transports of each
// TransportKind.
#pragma once

#include <string>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "tentacle/transport/domain.h"
#include "tentacle/transport/shared_memory.h"

namespace tentacle::transport {

/// Routes Fast DDS's own log through spdlog (once per process), so a process's log has one format.
void RouteFastDdsLog();

/// Loads the XML profiles once per process: `explicit_file`, else FASTRTPS_DEFAULT_PROFILES_FILE.
/// Fast DDS's own load_profiles() only logs a malformed file; here an unreadable or malformed
/// file throws TransportError naming it.
void LoadProfiles(const std::string& explicit_file);

/// Sets the transports of `kind` (TransportKind has the list) on a default participant QoS and
/// returns the kind it set. Shared memory is taken only when it fits in `shm_dir`
/// (shared_memory.h: the dead segments there are removed first); when it does not, kLocal
/// becomes kLoopback and kUdp plain UDP, with one warning naming the directory, and kShm throws
/// TransportError.
TransportKind ApplyTransport(eprosima::fastdds::dds::DomainParticipantQos& qos, TransportKind kind,
                             const std::string& shm_dir = kSharedMemoryDir);

/// The participant QoS of a Node named `name`: an XML participant profile named after the
/// process, or "tentacle", when one is loaded (then *transport_from_profile is true); otherwise
/// the defaults with ApplyTransport(*kind), which may change *kind (no room for shared memory).
eprosima::fastdds::dds::DomainParticipantQos NodeParticipantQos(const std::string& name,
                                                                TransportKind* kind,
                                                                bool* transport_from_profile);

/// DDS Security for one participant: the folder (`tentaclectl security init`) and the identity
/// in it. An empty dir: unsecured.
struct SecuritySettings {
  std::string dir, identity;
};
/// `dir` when not empty, else TENTACLE_SECURITY; `identity` when not empty, else
/// TENTACLE_SECURITY_IDENTITY, else `node_name`.
SecuritySettings ResolveSecurity(const std::string& dir, const std::string& identity,
                                 const std::string& node_name);
/// Checks the folder's files of the identity (libs/security) and sets the builtin plugins'
/// properties on `qos`. Throws TransportError naming the file that is missing, unreadable,
/// expired or mismatched: a secured participant is never silently an unsecured one.
void ApplySecurity(eprosima::fastdds::dds::DomainParticipantQos& qos,
                   const SecuritySettings& settings);

}  // namespace tentacle::transport
