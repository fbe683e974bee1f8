// Vibrotactile zones from the motor rotation (paper: three zones of 200 degrees from the rest
// position, one tactor per zone, cumulative: in zone 2 tactors 1 and 2 vibrate).
//
// Zone 0 is rest (no vibration) below rest_band_deg; zone k >= 1 starts at (k - 1) * 200
// degrees (zone 1 at rest_band_deg). A zone is entered exactly at its border and left only
// hysteresis_deg below it, so a rotation dithering on a border cannot make the band chatter,
// and coiling progress is still reported at the paper's borders. Because users perceive the
// onset of a tactor more than its steady vibration, a tactor that starts can give a brief
// stronger pulse. Time is an input: the library reads no clock and allocates nothing.
#pragma once

#include <array>
#include <cstddef>
#include <string>

namespace tentacle::haptics {

/// Most tactors an update can drive (the TactorCommand topic carries 8).
inline constexpr std::size_t kMaxTactors = 8;

struct ZonesConfig {
  /// Motor rotation per zone, degrees (paper: 200).
  double zone_width_deg = 200.0;
  /// Tactors, one per zone, [1, kMaxTactors] (paper: 3). Rotation past the last zone stays in it.
  std::size_t tactor_count = 3;
  /// Below this rotation the tentacle is at rest: zone 0, nothing vibrates, degrees.
  /// In (hysteresis_deg, zone_width_deg - hysteresis_deg).
  double rest_band_deg = 10.0;
  /// A zone is left only this far below its border, degrees, [0, zone_width_deg / 2).
  double hysteresis_deg = 5.0;
  /// Intensity of a tactor that is on, [0, 1]. Below 1 so the onset pulse stands out.
  float steady_intensity = 0.6f;
  /// Give a tactor that starts a brief stronger pulse.
  bool onset_enabled = true;
  /// Intensity of the onset pulse, [0, 1].
  float onset_intensity = 1.0f;
  /// Length of the onset pulse, s, >= 0.
  double onset_duration_s = 0.2;

  /// Why this config is unusable, naming the field; empty when it is valid.
  std::string Validate() const;
};

struct ZoneOutput {
  /// 0 at rest, then 1..tactor_count as the tentacle coils.
  int zone = 0;
  /// Tactors in use (config.tactor_count); intensity beyond them is 0.
  std::size_t tactor_count = 0;
  /// Per tactor, [0, 1]; 0 is off. Tactors 1..zone are on.
  std::array<float, kMaxTactors> intensity{};
  /// Some tactor is in its onset pulse.
  bool onset_active = false;
  /// The zone changed at this update.
  bool zone_changed = false;
};

/// The zone of `rotation_deg` without history (no hysteresis); 0 for NaN.
int ZoneOf(double rotation_deg, const ZonesConfig& config) noexcept;

class Zones {
 public:
  /// Throws std::invalid_argument with config.Validate()'s reason. Starts in zone 0.
  explicit Zones(const ZonesConfig& config = {});

  /// The pattern for `rotation_deg` (motor rotation since the rest position, degrees) at
  /// `time_s` (monotonic, s; only differences matter). A NaN rotation holds the last zone.
  ZoneOutput Update(double time_s, double rotation_deg) noexcept;

  /// Back to zone 0 with every tactor off.
  void Reset() noexcept;

  int zone() const noexcept { return zone_; }
  const ZonesConfig& config() const noexcept { return config_; }

 private:
  // Rotation at which zone k (1-based) starts, degrees.
  double Border(int zone) const noexcept;

  ZonesConfig config_;
  int zone_ = 0;
  // Until when each tactor's onset pulse lasts, s.
  std::array<double, kMaxTactors> onset_until_s_{};
};

}  // namespace tentacle::haptics
