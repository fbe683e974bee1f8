// When a scripted session does what, from its scenario (the one the simulators play) and the
// scenario's time zero: each EMG channel plays its own phases in order, the channels in parallel;
// the calibration of channel c is asked for inside that channel's rest and MVC phases (rest_s +
// mvc_s long, one after the other), 200 ms into them and with a rest 0.4 s shorter than the
// scenario's, so that neither phase of the calibration starts before the user does; steady
// state starts 1 s after the last calibration, and the session ends 1 s after the longest
// channel's phases.
#pragma once

#include <cstdint>
#include <vector>

#include "tentacle/config/scenario.pb.h"

namespace tentacle::session {

/// One calibration request (MVC, reference activation 1).
struct CalibrationStep {
  std::uint32_t channel = 0;
  std::int64_t request_at_ns = 0;  ///< CLOCK_REALTIME
  double rest_duration_s = 0.0;
  double contraction_duration_s = 0.0;
};

struct SessionPlan {
  double duration_s = 0.0;  ///< the longest channel's phases
  int channels = 1;         ///< EMG channels of the scenario (at least 1)
  /// The scenario has calibration phases (calibration_rest_s and calibration_mvc_s > 0);
  /// otherwise control uses the user's stored profiles.
  bool calibrates = false;
  std::vector<CalibrationStep> calibrations;  ///< one per channel when calibrates
  std::int64_t steady_state_at_ns = 0;
  std::int64_t end_at_ns = 0;
};

/// The plan of `scenario` started at `t0_ns` (CLOCK_REALTIME).
SessionPlan PlanSession(const tentacle::config::Scenario& scenario, std::int64_t t0_ns);

}  // namespace tentacle::session
