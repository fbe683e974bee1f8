// The paper's haptic test on the simulated rig (docs/experiments.md, "Zone feedback"): the user
// coils into a randomised target zone, holds, and uncoils; a hidden reference log (the paper's
// LED) records when the coiling servo's rotation crosses each zone border, and the band's own
// microsecond log when each tactor starts. The analysis gives the border -> tactor onset latency,
// the onsets per zone, and what a participant who counts the onsets would answer.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tentacle/config/scenario.pb.h"

namespace tentacle::experiment {

/// The paper's zones: 200 degrees of motor rotation each from the rest position; the reference
/// counts zone 1 from the haptics' rest band (10 degrees: nothing vibrates below it).
inline constexpr double kZoneWidthDeg = 200.0;
inline constexpr double kZoneRestBandDeg = 10.0;
inline constexpr int kZoneCount = 3;

/// The zone of a coiling rotation by the paper's borders: 0 below the rest band, then 1..3.
int ZoneOf(double rotation_deg);

/// `trials` target zones, each zone equally often (as near as `trials` allows), shuffled with
/// `seed`: the experiment's and `tentaclectl study zones`' randomisation.
std::vector<int> ZoneTargets(int trials, std::uint64_t seed);

struct ZoneTrialPlan {
  int index = 0;
  int target_zone = 1;
  double onset_s = 0;  ///< the biceps' contraction starts
  double coil_s = 0;   ///< contracted at `activation`, the tentacle coiling
  double activation = 0;
  double stop_s = 0;    ///< the biceps relaxes: the tentacle stops in its zone (the answer)
  double uncoil_s = 0;  ///< the triceps then uncoils it for this long, back to rest
};

struct ZonePlan {
  config::Scenario scenario;
  std::vector<ZoneTrialPlan> trials;
};

/// Two channels (the biceps coils, the triceps uncoils), calibrated first; per trial the biceps
/// contracts at 0.65-0.85 of the MVC for as long as it takes to stop near the middle of the
/// target zone (open loop: at the velocity law's speed for that activation), holds relaxed for
/// 1.5 s, and the triceps uncoils it.
ZonePlan PlanZoneTrials(int trials, std::uint64_t seed);

struct RotationSample {  ///< motor 1's state
  std::int64_t bus_ns = 0;
  double rotation_deg = 0;
};
struct TactorEvent {  ///< one row of the band simulator's log
  std::int64_t t_ns = 0;
  int tactor = 0;     ///< 1..3
  std::string event;  ///< "on", "change", "off"
  int intensity = 0;
};

/// The band simulator's log (t_s,tactor,event,intensity,cause; t_s CLOCK_REALTIME seconds with
/// µs). Throws std::runtime_error naming the file and line of a malformed row.
std::vector<TactorEvent> ReadTactorLog(const std::string& path);

/// A border crossed upwards (entering `zone`), interpolated between the two bus reads around it.
struct BorderCrossing {
  std::int64_t t_ns = 0;
  int zone = 0;
};

/// The hidden reference: every upward crossing of a zone's lower border (10, 200, 400 degrees).
std::vector<BorderCrossing> ReferenceCrossings(const std::vector<RotationSample>& rotation);

struct ZoneTrial {
  ZoneTrialPlan plan;
  int actual_zone = 0;  ///< the reference's zone when the tentacle stopped
  double stop_rotation_deg = 0;
  int answer = 0;  ///< the tactors that started during the coil (a counting participant)
  std::vector<double> onset_latency_ms;  ///< per border crossed, border -> that tactor's onset
  std::vector<int> crossed_zones;        ///< the zone each of those borders opens
  std::vector<int> onsets_per_tactor;    ///< starts of tactor 1..3 during the coil and the hold
  bool complete = false;
  std::string missing;
};

/// Each trial from its onset to the start of its uncoil (`zero_ns`: the session's time zero).
std::vector<ZoneTrial> AnalyzeZones(const std::vector<ZoneTrialPlan>& plan, std::int64_t zero_ns,
                                    const std::vector<RotationSample>& rotation,
                                    const std::vector<TactorEvent>& tactors);

/// {"trials": [...], "correct", "complete", "confusion" (target x answer counts), "latency"
/// (Stats per border and over all, ms), "onsets_per_zone_entered"}.
nlohmann::json ZonesReport(const std::vector<ZoneTrial>& trials);

/// Motor 1's rotation from the recording `mcap_path`. Throws std::runtime_error naming the file.
std::vector<RotationSample> ReadRotation(const std::string& mcap_path);

}  // namespace tentacle::experiment
