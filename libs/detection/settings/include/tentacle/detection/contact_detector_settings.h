// ContactDetectorConfig from its text-format schema (tentacle/config/detection_service.proto):
// the one translation both tentacle-detection and tentacle-detect use, so a lab replaying a rig
// log with the rig's file gets the rig's detector. A file names only the fields it changes; the
// rest keep the struct's defaults (contact_detector.h).
#pragma once

#include <string>

#include "tentacle/config/detection_service.pb.h"
#include "tentacle/detection/contact_detector.h"

namespace tentacle::detection {

/// `base` with every field that `settings` sets replaced. Throws tentacle::config::ConfigError
/// naming the field as the service's file spells it ("detector.cutoff_hz: 300 is not below ...")
/// when the result is invalid.
ContactDetectorConfig ContactDetectorConfigFromSettings(
    const tentacle::config::ContactDetectorSettings& settings,
    const ContactDetectorConfig& base = {});

/// Reads a DetectionServiceConfig text file (the service's --config) and returns its `detector`
/// block over `base`; errors (ConfigError) name the file and the field.
ContactDetectorConfig LoadContactDetectorConfig(const std::string& path,
                                                const ContactDetectorConfig& base = {});

}  // namespace tentacle::detection
