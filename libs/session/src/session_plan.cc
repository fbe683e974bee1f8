// The session's timeline from its scenario (session_plan.h).
#include "tentacle/session/session_plan.h"

#include <algorithm>
#include <map>

namespace tentacle::session {
namespace {

constexpr double kNsPerS = 1e9;
constexpr std::int64_t kRequestDelayNs = 200'000'000;  // into the channel's rest phase
constexpr double kRestShorterS = 0.4;                  // request delay + a margin at its end

}  // namespace

SessionPlan PlanSession(const tentacle::config::Scenario& scenario, std::int64_t t0_ns) {
  SessionPlan plan;
  std::map<std::uint32_t, double> channel_duration_s;
  for (const auto& phase : scenario.phases()) {
    channel_duration_s[phase.channel()] += phase.duration_s();
  }
  for (const auto& [channel, d] : channel_duration_s)
    plan.duration_s = std::max(plan.duration_s, d);
  plan.channels = static_cast<int>(std::max<std::uint32_t>(1, scenario.emg().channel_count()));
  const double rest_s = scenario.calibration_rest_s();
  const double mvc_s = scenario.calibration_mvc_s();
  plan.calibrates = rest_s > 0 && mvc_s > 0;
  for (int c = 0; c < plan.channels && plan.calibrates; ++c) {
    CalibrationStep step;
    step.channel = static_cast<std::uint32_t>(c);
    step.request_at_ns =
        t0_ns + static_cast<std::int64_t>(c * (rest_s + mvc_s) * kNsPerS) + kRequestDelayNs;
    step.rest_duration_s = rest_s - kRestShorterS;
    step.contraction_duration_s = mvc_s;
    plan.calibrations.push_back(step);
  }
  plan.steady_state_at_ns =
      t0_ns + static_cast<std::int64_t>((plan.channels * (rest_s + mvc_s) + 1.0) * kNsPerS);
  plan.end_at_ns = t0_ns + static_cast<std::int64_t>((plan.duration_s + 1.0) * kNsPerS);
  return plan;
}

}  // namespace tentacle::session
