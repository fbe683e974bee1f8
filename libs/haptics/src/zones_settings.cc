// Overlay of the set HapticZonesSettings fields on ZonesConfig, then validation.
#include "tentacle/haptics/zones_settings.h"

#include "tentacle/config/text_config.h"

namespace tentacle::haptics {

ZonesConfig ZonesConfigFromSettings(const tentacle::config::HapticZonesSettings& settings,
                                    const ZonesConfig& base) {
  ZonesConfig config = base;
  if (settings.has_zone_width_deg()) config.zone_width_deg = settings.zone_width_deg();
  if (settings.has_tactor_count()) config.tactor_count = settings.tactor_count();
  if (settings.has_rest_band_deg()) config.rest_band_deg = settings.rest_band_deg();
  if (settings.has_hysteresis_deg()) config.hysteresis_deg = settings.hysteresis_deg();
  if (settings.has_steady_intensity()) {
    config.steady_intensity = static_cast<float>(settings.steady_intensity());
  }
  if (settings.has_onset_enabled()) config.onset_enabled = settings.onset_enabled();
  if (settings.has_onset_intensity()) {
    config.onset_intensity = static_cast<float>(settings.onset_intensity());
  }
  if (settings.has_onset_duration_s()) config.onset_duration_s = settings.onset_duration_s();
  return tentacle::config::Validated(config, settings);
}

ZonesConfig LoadZonesConfig(const std::string& path) {
  return tentacle::config::LoadConverted<tentacle::config::HapticZonesSettings>(
      path, [](const tentacle::config::HapticZonesSettings& settings) {
        return ZonesConfigFromSettings(settings);
      });
}

}  // namespace tentacle::haptics
