// Zone tracking with a one-sided hysteresis band below each border, cumulative tactors and
// per-tactor onset pulses.
#include "tentacle/haptics/zones.h"

#include <cmath>
#include <stdexcept>

#include "tentacle/config/text_config.h"

namespace tentacle::haptics {
namespace {

bool InUnitRange(float value) { return value >= 0.0f && value <= 1.0f; }

// Zones whose start is at or below `rotation_deg`, counting from zone 1 at `first_deg`
// and zone k >= 2 at (k - 1) * width, at most `count`.
int ZonesReached(double rotation_deg, double first_deg, double width_deg, int count) {
  if (!(rotation_deg >= first_deg)) return 0;
  const int past_width = static_cast<int>(std::floor(rotation_deg / width_deg));
  const int zone = past_width + 1;
  return zone < count ? zone : count;
}

}  // namespace

std::string ZonesConfig::Validate() const {
  if (!(std::isfinite(zone_width_deg) && zone_width_deg > 0.0)) {
    return "zone_width_deg must be > 0, got " + config::FormatValue(zone_width_deg);
  }
  if (tactor_count < 1 || tactor_count > kMaxTactors) {
    return "tactor_count must be in [1, " + std::to_string(kMaxTactors) + "], got " +
           std::to_string(tactor_count);
  }
  if (!(hysteresis_deg >= 0.0 && hysteresis_deg < zone_width_deg / 2.0)) {
    return "hysteresis_deg must be in [0, zone_width_deg / 2 = " +
           config::FormatValue(zone_width_deg / 2.0) + "), got " +
           config::FormatValue(hysteresis_deg);
  }
  if (!(rest_band_deg > hysteresis_deg && rest_band_deg < zone_width_deg - hysteresis_deg)) {
    return "rest_band_deg must be in (hysteresis_deg " + config::FormatValue(hysteresis_deg) +
           ", zone_width_deg - hysteresis_deg " +
           config::FormatValue(zone_width_deg - hysteresis_deg) + "), got " +
           config::FormatValue(rest_band_deg);
  }
  if (!InUnitRange(steady_intensity)) {
    return "steady_intensity must be in [0, 1], got " +
           config::FormatValue(static_cast<double>(steady_intensity));
  }
  if (!InUnitRange(onset_intensity)) {
    return "onset_intensity must be in [0, 1], got " +
           config::FormatValue(static_cast<double>(onset_intensity));
  }
  if (!(std::isfinite(onset_duration_s) && onset_duration_s >= 0.0)) {
    return "onset_duration_s must be >= 0, got " + config::FormatValue(onset_duration_s);
  }
  return {};
}

int ZoneOf(double rotation_deg, const ZonesConfig& config) noexcept {
  return ZonesReached(rotation_deg, config.rest_band_deg, config.zone_width_deg,
                      static_cast<int>(config.tactor_count));
}

Zones::Zones(const ZonesConfig& config) : config_(config) {
  const std::string problem = config_.Validate();
  if (!problem.empty()) throw std::invalid_argument("haptic zones: " + problem);
}

void Zones::Reset() noexcept {
  zone_ = 0;
  onset_until_s_.fill(0.0);
}

double Zones::Border(int zone) const noexcept {
  return zone <= 1 ? config_.rest_band_deg : (zone - 1) * config_.zone_width_deg;
}

ZoneOutput Zones::Update(double time_s, double rotation_deg) noexcept {
  const int previous = zone_;
  if (!std::isnan(rotation_deg)) {
    const int reached = ZoneOf(rotation_deg, config_);
    if (reached > zone_) {
      zone_ = reached;  // entered exactly at the border
    } else {
      // Leave a zone only once the rotation is a hysteresis below its border.
      while (zone_ > 0 && rotation_deg < Border(zone_) - config_.hysteresis_deg) --zone_;
    }
  }
  // Tactors that start now get their onset pulse; tactors that stop forget theirs.
  for (int tactor = 0; tactor < static_cast<int>(config_.tactor_count); ++tactor) {
    const bool was_on = tactor < previous;
    const bool is_on = tactor < zone_;
    if (is_on && !was_on) onset_until_s_[tactor] = time_s + config_.onset_duration_s;
    if (!is_on) onset_until_s_[tactor] = time_s;
  }

  ZoneOutput output;
  output.zone = zone_;
  output.tactor_count = config_.tactor_count;
  output.zone_changed = zone_ != previous;
  for (int tactor = 0; tactor < zone_; ++tactor) {
    const bool pulsing = config_.onset_enabled && time_s < onset_until_s_[tactor];
    output.intensity[tactor] = pulsing ? config_.onset_intensity : config_.steady_intensity;
    output.onset_active = output.onset_active || pulsing;
  }
  return output;
}

}  // namespace tentacle::haptics
