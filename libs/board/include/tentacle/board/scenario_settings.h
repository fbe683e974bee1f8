// The one translator from the shared scenario file (tentacle.config.Scenario, scenario.proto) to
// the synthesiser's plain settings, with the checks the schema cannot express (ranges, phase
// channels within the channel count, band edges below Nyquist).
#pragma once

#include <string>

#include "tentacle/board/emg_synth.h"

namespace tentacle::config {
class Scenario;
}

namespace tentacle::board {

/// Settings from the scenario's seed, phases and emg section (schema defaults where unset).
/// Throws config::ConfigError for a phase without duration_s; does not check ranges, because
/// overrides (--rate, --channels) come first, then ValidateSynthSettings().
SynthSettings SynthSettingsFromScenario(const config::Scenario& scenario);

/// Loads `path` strictly (config::LoadTextFile) and translates it; applies `rate_hz` and
/// `channel_count` when > 0. Throws config::ConfigError naming the file and the field.
SynthSettings LoadSynthSettings(const std::string& path, double rate_hz = 0.0,
                                int channel_count = 0);

}  // namespace tentacle::board
