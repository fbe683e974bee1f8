// Where a participant lives: its domain id and its transports, from flags or the environment.
// No DDS types, so configuration code can check them before any participant exists.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

namespace tentacle::transport {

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

/// `requested` when >= 0 (at most 232), else TENTACLE_DOMAIN from the environment, else 0.
/// Throws TransportError naming the bad value.
int ResolveDomain(int requested);
/// `requested` when not empty, else TENTACLE_TRANSPORT from the environment, else "local".
/// Throws TransportError naming the bad value.
TransportKind ResolveTransport(std::string_view requested);

}  // namespace tentacle::transport
