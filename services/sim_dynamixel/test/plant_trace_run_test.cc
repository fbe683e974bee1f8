// The offline trace of tentacle-plant-trace against its scenario: the paper's law (nothing
// during the calibration, proportional above 0.3, the other way for "uncoil", still for a
// "flick"), the travel limit, the contact, the primed low-pass and a deterministic result.
#include "plant_trace_run.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "scenario_plant.h"
#include "tentacle/config/text_config.h"

namespace tentacle::sim_dynamixel {
namespace {

config::Scenario Load(const std::string& name) {
  config::Scenario scenario;
  config::LoadTextFile(std::string(TENTACLE_SOURCE_DIR) + "/deploy/scenarios/" + name, scenario);
  return scenario;
}

Trace RunOf(const config::Scenario& scenario, const TraceOptions& options = {}) {
  return RunTrace(scenario, PlantParamsFromScenario(scenario), options);
}

TEST(PlantTraceRun, TheGraspScenarioGivesThePapersLawAndAContact) {
  const config::Scenario scenario = Load("grasp_200g.txtpb");
  const TraceOptions options;
  const Trace trace = RunOf(scenario, options);
  ASSERT_FALSE(trace.rows.empty());
  EXPECT_DOUBLE_EQ(trace.calibration_end_s, 6.0);
  // 500 Hz rows of a 1 kHz plant.
  EXPECT_NEAR(trace.rows[1].t_s - trace.rows[0].t_s, 1.0 / options.rate_hz, 1e-9);
  EXPECT_DOUBLE_EQ(trace.rows[0].filtered_ma, trace.rows[0].current_ma) << "primed";
  bool coiled = false, uncoiled = false;
  for (const auto& r : trace.rows) {
    if (r.t_s <= trace.calibration_end_s) {
      EXPECT_EQ(r.goal_rad_s, 0.0) << "the calibration's MVC moves nothing, t = " << r.t_s;
    }
    EXPECT_LE(std::fabs(r.goal_rad_s), options.max_velocity_rad_s + 1e-6);
    if (r.motor_deg >= options.travel_limit_deg) {
      EXPECT_LE(r.goal_rad_s, 0.0);
    }
    // "coil" holds 0.45 from t = 9 s to 14 s: (0.45 - 0.3) / 0.7 of the limit.
    if (r.t_s > 9.01 && r.t_s < 13.99) {
      EXPECT_NEAR(r.goal_rad_s, 7.9 * 0.15 / 0.7, 1e-5) << r.t_s;
      coiled = true;
    }
    // The flick (0.7 for 0.15 s from t = 19 s) toggles the direction; it does not move.
    if (r.t_s > 19.0 && r.t_s < 19.15) {
      EXPECT_EQ(r.goal_rad_s, 0.0) << r.t_s;
    }
    if (r.goal_rad_s < 0.0) uncoiled = true;
  }
  EXPECT_TRUE(coiled);
  EXPECT_TRUE(uncoiled);
  ASSERT_TRUE(std::isfinite(trace.contact_s));
  EXPECT_GT(trace.contact_s, 9.0);
  EXPECT_LT(trace.contact_s, 14.0);
  // The plot ends at the first relax after the calibration (t = 17 s).
  EXPECT_NEAR(trace.plot_end_s, 17.0, 1e-9);
  // Squeezing the object raises the current: the paper's detection signal.
  EXPECT_GT(MeanOver(trace, trace.contact_s + 0.9, trace.contact_s + 1.1, true),
            MeanOver(trace, trace.contact_s - 1.0, trace.contact_s - 0.1, true) + 20.0);
  EXPECT_GT(SlopeOver(trace, trace.contact_s, trace.contact_s + 0.5), 0.0);
  EXPECT_GT(NoiseOver(trace, trace.contact_s - 1.0, trace.contact_s - 0.1), 0.0);
}

TEST(PlantTraceRun, TheTravelLimitStopsCoilingWithoutAnObject) {
  config::Scenario scenario = Load("grasp_200g.txtpb");
  scenario.mutable_object()->set_present(false);
  scenario.clear_phases();
  auto* coil = scenario.add_phases();
  coil->set_label("coil");
  coil->set_duration_s(20.0);  // 7.9 rad/s for 20 s would be far past 600 degrees
  coil->set_start_activation(1.0);
  scenario.set_calibration_rest_s(0);
  scenario.set_calibration_mvc_s(0);
  const Trace trace = RunOf(scenario);
  EXPECT_FALSE(std::isfinite(trace.contact_s));
  // Held at the limit (the goal toggles off and on as the cables let the motor dither around
  // it) instead of running on for the 20 s, 9000 degrees the activation asks for.
  double goal_sum = 0.0;
  int late_rows = 0;
  for (const auto& r : trace.rows) {
    EXPECT_LT(r.motor_deg, 630.0) << r.t_s;
    if (r.t_s > 10.0) {
      goal_sum += r.goal_rad_s;
      ++late_rows;
    }
  }
  ASSERT_GT(late_rows, 0);
  EXPECT_LT(goal_sum / late_rows, 0.5 * 7.9);
  EXPECT_GT(trace.rows.back().motor_deg, 590.0);
  EXPECT_NEAR(trace.rows.front().goal_rad_s, 7.9, 1e-5) << "full speed at activation 1";
}

TEST(PlantTraceRun, IsDeterministic) {
  const config::Scenario scenario = Load("grasp_90g.txtpb");
  const Trace a = RunOf(scenario);
  const Trace b = RunOf(scenario);
  ASSERT_EQ(a.rows.size(), b.rows.size());
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    ASSERT_EQ(a.rows[i].current_ma, b.rows[i].current_ma) << i;
    ASSERT_EQ(a.rows[i].filtered_ma, b.rows[i].filtered_ma) << i;
  }
}

}  // namespace
}  // namespace tentacle::sim_dynamixel
