// Overlay of the set ContactDetectorSettings fields on ContactDetectorConfig, then validation.
#include "tentacle/detection/contact_detector_settings.h"

#include "tentacle/config/text_config.h"

namespace tentacle::detection {

ContactDetectorConfig ContactDetectorConfigFromSettings(
    const tentacle::config::ContactDetectorSettings& s, const ContactDetectorConfig& base) {
  ContactDetectorConfig c = base;
  if (s.has_sample_rate_hz()) c.sample_rate_hz = s.sample_rate_hz();
  if (s.has_median_samples()) c.median_samples = s.median_samples();
  if (s.has_cutoff_hz()) c.cutoff_hz = s.cutoff_hz();
  if (s.has_settle_s()) c.settle_s = s.settle_s();
  if (s.has_baseline_s()) c.baseline_s = s.baseline_s();
  if (s.has_k()) c.k = s.k();
  if (s.has_consecutive()) c.consecutive = s.consecutive();
  if (s.has_robust()) c.robust = s.robust();
  if (s.has_motion_compensation()) c.motion_compensation = s.motion_compensation();
  if (s.has_motion_threshold_rad_s()) c.motion_threshold_rad_s = s.motion_threshold_rad_s();
  if (s.has_min_sigma_ma_s()) c.min_sigma_ma_s = s.min_sigma_ma_s();
  if (s.has_max_gap_s()) c.max_gap_s = s.max_gap_s();
  const std::string problem = ValidateConfig(c);
  if (!problem.empty()) throw tentacle::config::ConfigError("detector." + problem);
  return c;
}

ContactDetectorConfig LoadContactDetectorConfig(const std::string& path,
                                                const ContactDetectorConfig& base) {
  return tentacle::config::LoadConverted<tentacle::config::DetectionServiceConfig>(
      path, [&base](const tentacle::config::DetectionServiceConfig& config) {
        return ContactDetectorConfigFromSettings(config.detector(), base);
      });
}

}  // namespace tentacle::detection
