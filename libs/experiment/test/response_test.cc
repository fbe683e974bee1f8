// The response experiment's plan (a valid session: calibration first, the trials' phases where
// the plan says, seeded) and its analysis on synthetic samples with known intervals, incomplete
// trials named by what is missing.
#include "tentacle/experiment/response.h"

#include <gtest/gtest.h>

#include <map>

#include "tentacle/experiment/svg.h"

namespace tentacle::experiment {
namespace {

const ResponseConfiguration& Config(const std::string& name) {
  for (const auto& c : ResponseConfigurations()) {
    if (c.name == name) return c;
  }
  throw std::runtime_error("no configuration " + name);
}

// Where each channel's phases put each label's starts, s.
std::map<int, std::vector<std::pair<std::string, double>>> Starts(const config::Scenario& s) {
  std::map<int, std::vector<std::pair<std::string, double>>> starts;
  std::map<int, double> t;
  for (const auto& p : s.phases()) {
    const int c = static_cast<int>(p.channel());
    starts[c].emplace_back(p.label(), t[c]);
    t[c] += p.duration_s();
  }
  return starts;
}

TEST(ResponsePlan, OneChannelTrialsAfterTheCalibration) {
  const ResponsePlan plan = PlanResponseTrials(Config("one_channel_biceps"), 30, 7);
  ASSERT_EQ(plan.trials.size(), 30u);
  EXPECT_EQ(plan.scenario.emg().channel_count(), 1u);
  EXPECT_EQ(plan.scenario.phases(0).label(), "rest");
  EXPECT_EQ(plan.scenario.phases(1).label(), "mvc");
  const auto starts = Starts(plan.scenario);
  ASSERT_EQ(starts.size(), 1u);
  std::vector<double> contractions;
  for (const auto& [label, at] : starts.at(0)) {
    if (label == "contract") contractions.push_back(at);
  }
  ASSERT_EQ(contractions.size(), 30u);
  double last_end = 6;
  for (std::size_t i = 0; i < 30; ++i) {
    const ResponseTrialPlan& t = plan.trials[i];
    EXPECT_EQ(t.channel, 0);
    EXPECT_NEAR(contractions[i], t.onset_s, 1e-9);
    EXPECT_GE(t.onset_s - last_end, 1.0 - 1e-9) << "rest before trial " << i;
    EXPECT_GE(t.rise_s, 0.05);
    EXPECT_LE(t.rise_s, 0.30);
    EXPECT_GE(t.peak, 0.45);
    EXPECT_LE(t.peak, 1.0);
    last_end = t.onset_s + t.rise_s + t.hold_s + 0.1;
  }
  // Seeded: the same seed, the same session; another seed, another.
  EXPECT_EQ(PlanResponseTrials(Config("one_channel_biceps"), 30, 7).scenario.DebugString(),
            plan.scenario.DebugString());
  EXPECT_NE(PlanResponseTrials(Config("one_channel_biceps"), 30, 8).trials[0].rise_s,
            plan.trials[0].rise_s);
}

TEST(ResponsePlan, TwoChannelsTakeTurnsWithTheSameContraction) {
  const ResponsePlan plan = PlanResponseTrials(Config("two_channel"), 6, 3);
  EXPECT_EQ(plan.scenario.emg().channel_count(), 2u);
  const auto starts = Starts(plan.scenario);
  ASSERT_EQ(starts.size(), 2u);
  for (std::size_t i = 0; i < plan.trials.size(); ++i) {
    EXPECT_EQ(plan.trials[i].channel, static_cast<int>(i % 2));
    if (i % 2 == 1) {
      EXPECT_EQ(plan.trials[i].peak, plan.trials[i - 1].peak);
      EXPECT_EQ(plan.trials[i].rise_s, plan.trials[i - 1].rise_s);
    }
  }
  // Both channels' timelines end together, after the last trial.
  double end0 = 0, end1 = 0;
  for (const auto& p : plan.scenario.phases()) (p.channel() == 0 ? end0 : end1) += p.duration_s();
  EXPECT_NEAR(end0, end1, 1e-9);
  EXPECT_THROW(PlanResponseTrials(Config("two_channel"), 0, 3), std::invalid_argument);
}

constexpr std::int64_t kZero = 1'700'000'000'000'000'000LL;
std::int64_t At(double s) { return kZero + static_cast<std::int64_t>(s * 1e9); }

TEST(ResponseAnalysis, ReadsEachIntervalOffTheSamples) {
  std::vector<ResponseTrialPlan> plan(3);
  plan[0].onset_s = 10;
  plan[1].onset_s = 12;
  plan[2].onset_s = 14;
  std::vector<ActivationSample> activations;
  std::vector<MotorSample> motor;
  for (int ms = 9000; ms < 17000; ++ms) {
    const double t = ms / 1000.0;
    // Trial 0 crosses 40 ms after its onset; trial 1 at 55 ms; trial 2 never.
    const bool on = (t >= 10.040 && t < 10.6) || (t >= 12.055 && t < 12.6);
    activations.push_back({At(t), on});
    MotorSample m;
    m.bus_ns = At(t) + 800'000;  // read 0.8 ms into each millisecond
    // The goal follows the crossing, written 0.5 ms after it (goal_write_ns on the first sample
    // after the write only); the shaft's speed reaches 0.1 rad/s from 10.0465 s in trial 0
    // (first read at 10.0478 s); trial 1 never moves.
    if ((t >= 10.040 && t < 10.6) || (t >= 12.055 && t < 12.6)) m.goal_rad_s = 2.0;
    if (ms == 10040 || ms == 12055) m.goal_write_ns = At(t) + 500'000;
    if (t >= 10.0465 && t < 10.7) m.velocity_rad_s = 1.0;
    motor.push_back(m);
  }
  const auto trials = AnalyzeResponse(plan, kZero, activations, motor);
  ASSERT_EQ(trials.size(), 3u);
  ASSERT_TRUE(trials[0].complete) << trials[0].missing;
  EXPECT_NEAR(trials[0].onset_to_threshold_ms, 40.0, 1e-6);
  EXPECT_NEAR(trials[0].threshold_to_bus_ms, 0.5, 1e-6);
  EXPECT_NEAR(trials[0].bus_to_motion_ms, 47.8 - 40.5, 1e-6);
  EXPECT_NEAR(trials[0].onset_to_motion_ms, 47.8, 1e-6);
  EXPECT_NEAR(trials[0].onset_to_bus_ms, 40.5, 1e-6);
  EXPECT_NEAR(trials[0].threshold_to_motion_ms, 7.8, 1e-6);
  EXPECT_FALSE(trials[1].complete);
  EXPECT_EQ(trials[1].missing, "motion");
  EXPECT_FALSE(trials[2].complete);
  EXPECT_EQ(trials[2].missing, "threshold");

  const nlohmann::json report = ResponseReport(Config("two_channel"), trials);
  EXPECT_EQ(report["complete"], 1);
  EXPECT_EQ(report["incomplete"], 2);
  EXPECT_EQ(report["trials"].size(), 3u);
  EXPECT_EQ(report["intervals"]["onset_to_motion"]["n"], 1);
  EXPECT_NEAR(report["intervals"]["onset_to_threshold"]["mean"].get<double>(), 40.0, 1e-6);
  EXPECT_EQ(report["trials"][1]["missing"], "motion");
}

TEST(Svg, StackedBarsAreAnSvgDocumentWithEveryRow) {
  const std::string svg =
      StackedBars("a <title>", {"one", "two"}, {{"trial 1", {40, 1, 7}}, {"trial 2", {55, 1}}},
                  "ms", {{58, 96, 77, "paper 77 ± 19 ms"}});
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("a &lt;title&gt;"), std::string::npos);
  EXPECT_NE(svg.find("trial 2"), std::string::npos);
  EXPECT_NE(svg.find("paper 77"), std::string::npos);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
}

}  // namespace
}  // namespace tentacle::experiment
