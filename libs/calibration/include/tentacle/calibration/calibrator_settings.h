// CalibratorConfig from its text-format schema (tentacle/config/calibrator.proto): a settings
// file names only the fields it changes; the rest keep the struct's defaults.
#pragma once

#include <string>

#include "tentacle/calibration/calibrator.h"
#include "tentacle/config/calibrator.pb.h"

namespace tentacle::calibration {

/// `base` with every field that `settings` sets replaced. Throws tentacle::config::ConfigError
/// naming the field when the result is invalid.
CalibratorConfig CalibratorConfigFromSettings(const tentacle::config::CalibratorSettings& settings,
                                              const CalibratorConfig& base = {});

/// Reads a CalibratorSettings text file; errors (ConfigError) name the file and the field.
CalibratorConfig LoadCalibratorConfig(const std::string& path);

}  // namespace tentacle::calibration
