// Participant setup shared by every Node and by the benchmark's bare Fast DDS path
// (services/bench), so that both always run on identical transports: Fast DDS's log routed
// through spdlog, the XML profiles loaded and checked, and the participant transports of each
// TransportKind.
#pragma once

#include <string>

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include "tentacle/transport/domain.h"

namespace tentacle::transport {

/// Routes Fast DDS's own log through spdlog (once per process), so a process's log has one format.
void RouteFastDdsLog();

/// Loads the XML profiles once per process: `explicit_file`, else FASTRTPS_DEFAULT_PROFILES_FILE.
/// Fast DDS's own load_profiles() only logs a malformed file; here an unreadable or malformed
/// file throws TransportError naming it.
void LoadProfiles(const std::string& explicit_file);

/// Sets the transports of `kind` (TransportKind has the list) on a default participant QoS.
void ApplyTransport(eprosima::fastdds::dds::DomainParticipantQos& qos, TransportKind kind);

/// The participant QoS of a Node named `name`: an XML participant profile named after the
/// process, or "tentacle", when one is loaded (then *transport_from_profile is true); otherwise
/// the defaults with ApplyTransport(kind).
eprosima::fastdds::dds::DomainParticipantQos NodeParticipantQos(const std::string& name,
                                                                TransportKind kind,
                                                                bool* transport_from_profile);

}  // namespace tentacle::transport
