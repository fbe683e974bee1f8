// Overlay of the set CalibratorSettings fields on CalibratorConfig, then validation.
#include "tentacle/calibration/calibrator_settings.h"

#include "tentacle/config/text_config.h"

namespace tentacle::calibration {

CalibratorConfig CalibratorConfigFromSettings(const tentacle::config::CalibratorSettings& settings,
                                              const CalibratorConfig& base) {
  CalibratorConfig config = base;
  if (settings.has_sample_rate_hz()) config.sample_rate_hz = settings.sample_rate_hz();
  if (settings.has_max_phase_duration_s()) {
    config.max_phase_duration_s = settings.max_phase_duration_s();
  }
  if (settings.has_rest_settle_s()) config.rest_settle_s = settings.rest_settle_s();
  if (settings.has_contraction_settle_s()) {
    config.contraction_settle_s = settings.contraction_settle_s();
  }
  if (settings.has_mvc_quantile()) config.mvc_quantile = settings.mvc_quantile();
  if (settings.has_rvc_quantile()) config.rvc_quantile = settings.rvc_quantile();
  if (settings.has_margin_spread_factor()) {
    config.margin_spread_factor = settings.margin_spread_factor();
  }
  if (settings.has_margin_absolute_counts()) {
    config.margin_absolute_counts = settings.margin_absolute_counts();
  }
  if (settings.has_max_saturated_fraction()) {
    config.max_saturated_fraction = settings.max_saturated_fraction();
  }
  if (settings.has_wait_for_next_phase()) {
    config.wait_for_next_phase = settings.wait_for_next_phase();
  }
  return tentacle::config::Validated(config, settings);
}

CalibratorConfig LoadCalibratorConfig(const std::string& path) {
  return tentacle::config::LoadConverted<tentacle::config::CalibratorSettings>(
      path, [](const tentacle::config::CalibratorSettings& settings) {
        return CalibratorConfigFromSettings(settings);
      });
}

}  // namespace tentacle::calibration
