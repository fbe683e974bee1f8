// Scenario (Protobuf) -> SynthSettings.
#include "tentacle/board/scenario_settings.h"

#include <algorithm>
#include <string>

#include "tentacle/config/scenario.pb.h"
#include "tentacle/config/text_config.h"

namespace tentacle::board {

SynthSettings SynthSettingsFromScenario(const config::Scenario& scenario) {
  SynthSettings s;
  const config::EmgSimulation& emg = scenario.emg();
  s.seed = scenario.seed();
  s.channel_count = static_cast<int>(std::min<std::uint32_t>(emg.channel_count(), 1000));
  s.sample_rate_hz = emg.sample_rate_hz();
  s.adc_bits = static_cast<int>(std::min<std::uint32_t>(emg.adc_bits(), 1000));
  s.dc_offset_counts = emg.dc_offset_counts();
  s.mvc_amplitude_counts = emg.mvc_amplitude_counts();
  s.rest_noise_counts = emg.rest_noise_counts();
  s.hum_amplitude_counts = emg.hum_amplitude_counts();
  s.hum_frequency_hz = emg.hum_frequency_hz();
  s.artefact_rate_per_s = emg.artefact_rate_per_s();
  s.artefact_amplitude_counts = emg.artefact_amplitude_counts();
  s.fatigue_per_s = emg.fatigue_per_s();
  s.band_low_hz = emg.band_low_hz();
  s.band_high_hz = emg.band_high_hz();
  s.amplitude_fluctuation = emg.amplitude_fluctuation();
  for (const config::ActivationPhase& phase : scenario.phases()) {
    ActivationPhase p;
    p.label = phase.label();
    if (!phase.has_duration_s()) {
      // Not the proto's 0 default passed on silently: a phase without a length is a typo.
      throw config::ConfigError("phases[" + std::to_string(s.phases.size()) + "] ('" +
                                phase.label() + "'): duration_s is missing");
    }
    p.duration_s = phase.duration_s();
    p.start_activation = phase.start_activation();
    p.end_activation = phase.has_end_activation() ? phase.end_activation() : p.start_activation;
    p.channel = static_cast<int>(std::min<std::uint32_t>(phase.channel(), 1000));
    s.phases.push_back(p);
  }
  return s;
}

SynthSettings LoadSynthSettings(const std::string& path, double rate_hz, int channel_count) {
  SynthSettings settings = config::LoadConverted<config::Scenario>(path, SynthSettingsFromScenario);
  if (rate_hz > 0.0) settings.sample_rate_hz = rate_hz;
  if (channel_count > 0) settings.channel_count = channel_count;
  const std::string error = ValidateSynthSettings(settings);
  if (!error.empty()) throw config::ConfigError(path + ": " + error);
  return settings;
}

}  // namespace tentacle::board
