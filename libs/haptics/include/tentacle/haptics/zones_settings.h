// ZonesConfig from its text-format schema (tentacle/config/haptics.proto): a settings file
// names only the fields it changes; the rest keep the struct's defaults.
#pragma once

#include <string>

#include "tentacle/config/haptics.pb.h"
#include "tentacle/haptics/zones.h"

namespace tentacle::haptics {

/// `base` with every field that `settings` sets replaced. Throws tentacle::config::ConfigError
/// naming the field when the result is invalid.
ZonesConfig ZonesConfigFromSettings(const tentacle::config::HapticZonesSettings& settings,
                                    const ZonesConfig& base = {});

/// Reads a HapticZonesSettings text file; errors (ConfigError) name the file and the field.
ZonesConfig LoadZonesConfig(const std::string& path);

}  // namespace tentacle::haptics
