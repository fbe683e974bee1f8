// The paper's response-time experiment on the simulated rig, on the paper's terms (docs/
// experiments.md): per trial, the simulated muscle's contraction start (EMG onset) -> the
// activation crossing the threshold -> the goal velocity on the servo bus -> the shaft's first
// motion. PlanResponseTrials writes the session (a scenario with seeded contraction strengths,
// rise times and holds); AnalyzeResponse reads the intervals off the recorded samples.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tentacle/config/scenario.pb.h"

namespace tentacle::experiment {

/// One configuration of the rig the trials run on.
struct ResponseConfiguration {
  std::string name;  ///< "one_channel_biceps", ...
  std::string description;
  int channels = 1;            ///< EMG channels the user drives (1: the biceps only)
  std::string control_config;  ///< tentacle-control's configuration (text format)
};

/// The configurations the experiment runs: the paper's (one channel, the biceps; motion as soon
/// as the activation crosses the threshold), the shipped one-channel mode (its flick window
/// holds motion back 0.3 s) and the two-channel mode.
const std::vector<ResponseConfiguration>& ResponseConfigurations();

struct ResponseTrialPlan {
  int index = 0;
  int channel = 0;     ///< the EMG channel that contracts (1: the triceps, uncoiling)
  double onset_s = 0;  ///< contraction start, s after the session's time zero
  double rise_s = 0;   ///< from rest to the peak, linear
  double peak = 0;     ///< activation at the peak (fraction of the MVC)
  double hold_s = 0;   ///< at the peak
};

struct ResponsePlan {
  config::Scenario scenario;
  std::vector<ResponseTrialPlan> trials;
};

/// `trials` contractions after the calibration, strengths 0.45-1.0 of the MVC, rise times
/// 50-300 ms, holds 0.35-0.6 s, 1.0-1.8 s of rest between them, drawn from `seed`. With two
/// channels the biceps (coil) and the triceps (uncoil) take turns with the same contraction,
/// so the tentacle returns.
ResponsePlan PlanResponseTrials(const ResponseConfiguration& configuration, int trials,
                                std::uint64_t seed);

/// What the analysis reads of the recording.
struct ActivationSample {
  std::int64_t origin_ns = 0;  ///< the EMG sample's acquisition time (header.origin_time_ns)
  bool intention = false;
};
struct MotorSample {               ///< the coiling servo's (motor 1)
  std::int64_t bus_ns = 0;         ///< bus_time_ns
  std::int64_t goal_write_ns = 0;  ///< goal_write_time_ns (0: none since the last sample)
  double goal_rad_s = 0;
  double velocity_rad_s = 0;
};

/// The shaft moves once its Present Velocity reaches this, rad/s (4 units of 0.229 rpm).
inline constexpr double kMotionRadS = 0.1;

struct ResponseTrial {
  ResponseTrialPlan plan;
  bool complete = false;
  std::string missing;  ///< what was not seen when incomplete: "threshold", "goal", "motion"
  double onset_to_threshold_ms = 0, threshold_to_bus_ms = 0, bus_to_motion_ms = 0;
  double threshold_to_motion_ms = 0, onset_to_bus_ms = 0, onset_to_motion_ms = 0;
};

/// Each planned trial, measured in its own window (onset to the next onset): the first
/// activation with the intention on, the first goal of the trial's direction written to the bus
/// after it, and the first Present Velocity of that direction of at least kMotionRadS after
/// that. `zero_ns` is the session's time zero (CLOCK_REALTIME). Samples in time order.
std::vector<ResponseTrial> AnalyzeResponse(const std::vector<ResponseTrialPlan>& plan,
                                           std::int64_t zero_ns,
                                           const std::vector<ActivationSample>& activations,
                                           const std::vector<MotorSample>& motor);

/// The intervals the report gives, in order: name and what it measures.
const std::vector<std::pair<std::string, std::string>>& ResponseIntervals();

/// {"name", "description", "channels", "trials": [...], "complete", "incomplete",
/// "intervals": {name: Stats}} (ms).
nlohmann::json ResponseReport(const ResponseConfiguration& configuration,
                              const std::vector<ResponseTrial>& trials);

/// The samples of the recording `mcap_path` the analysis reads. Throws std::runtime_error
/// naming the file when it cannot be read.
void ReadResponseSamples(const std::string& mcap_path, std::vector<ActivationSample>* activations,
                         std::vector<MotorSample>* motor);

}  // namespace tentacle::experiment
