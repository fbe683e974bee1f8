// The dashboard's model of the rig: every sample of the topics it draws goes in (live from DDS or
// from a recording, the same either way), and TakeFrame() gives the page what changed since the
// last frame as one JSON object, decimated (series.h) so that a browser tab stays light at the
// rig's full rates. No DDS and no clock of its own: every time comes from the samples, and "now"
// from the caller, so a recording plays exactly as the rig ran.
//
// It also runs the contact detector beside tentacle-detection, fed exactly as the service feeds
// its own (detection/motor_feed.h) with the rig's detection config, to draw the slope the
// detector compares with its threshold: the service publishes only its decisions.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "actuationPubSubTypes.h"
#include "calibrationPubSubTypes.h"
#include "controlPubSubTypes.h"
#include "detectionPubSubTypes.h"
#include "emgPubSubTypes.h"
#include "hapticsPubSubTypes.h"
#include "tentacle/dashboard/series.h"
#include "tentacle/detection/contact_detector.h"
#include "tentaclePubSubTypes.h"

namespace tentacle::dashboard {

struct ModelOptions {
  /// Length of a decimation bucket, s: each plotted signal sends 2 points per bucket at most.
  double bucket_s = 0.01;
  /// The detector mirrored for its slope and threshold; empty: none drawn.
  std::optional<detection::ContactDetectorConfig> detector;
  std::vector<int> detector_motors{1};  ///< tentacle-detection's motor_ids
  bool coil_only = true;                ///< tentacle-detection's coil_only
};

class DashboardModel {
 public:
  explicit DashboardModel(ModelOptions options = {});

  void OnEmgFrame(const msg::EmgFrame& frame);
  void OnEnvelope(const msg::EmgEnvelope& envelope);
  void OnActivation(const msg::Activation& activation);
  void OnVelocity(const msg::VelocityCommand& command);
  void OnMotorState(const msg::MotorState& state);
  void OnContact(const msg::ContactEvent& event);
  void OnTactorState(const msg::TactorState& state);
  void OnTentacleState(const msg::TentacleState& state);
  void OnCalibrationState(const msg::CalibrationState& state);
  /// The health table (monitor::HealthBoard::ToJson()), sent with the next frame.
  void SetHealth(nlohmann::json health);

  /// What changed since the last frame at `now_s` (Unix time, s, or the recording's):
  /// {"time", "series": {name: {"t": [...], "v": [...]}}, "contacts": [...], "state": {...},
  /// "health": {...} when it changed}. docs/web.md lists the names.
  nlohmann::json TakeFrame(double now_s);
  /// Forgets every sample and state (a recording was seeked).
  void Clear();

  /// Samples taken in, by kind ("emg_raw", "motor_state", ...).
  const std::map<std::string, std::uint64_t>& counts() const { return counts_; }

 private:
  Series& SeriesOf(const std::string& name);
  void Count(const char* kind) { ++counts_[kind]; }

  ModelOptions options_;
  std::map<std::string, Series> series_;
  std::map<int, detection::ContactDetector> detectors_;
  std::int64_t detector_start_ns_ = 0;
  nlohmann::json contacts_ = nlohmann::json::array();
  nlohmann::json state_ = nlohmann::json::object();
  nlohmann::json health_;
  bool health_fresh_ = false;
  std::map<std::string, std::uint64_t> counts_;
};

}  // namespace tentacle::dashboard
