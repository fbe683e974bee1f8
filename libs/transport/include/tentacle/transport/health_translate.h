// Translator of the health topic: tentacle::msg::Health <-> telemetry::ProcessHealth.
#pragma once

#include "healthPubSubTypes.h"
#include "tentacle/telemetry/endpoint_stats.h"

namespace tentacle::transport {

/// Fills `out` (header untouched); at most 64 endpoints are carried, the rest are dropped.
void ToHealthMsg(const telemetry::ProcessHealth& health, msg::Health& out);
telemetry::ProcessHealth FromHealthMsg(const msg::Health& health);

}  // namespace tentacle::transport
