// The zone experiment: the paper's zones, balanced seeded targets, a plan whose coils aim at
// them, the band's log read (and a malformed row named), the reference's interpolated crossings,
// and the analysis on synthetic samples with known latencies.
#include "tentacle/experiment/zones.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>

namespace tentacle::experiment {
namespace {

TEST(Zones, ZoneOfThePapersBorders) {
  EXPECT_EQ(ZoneOf(0), 0);
  EXPECT_EQ(ZoneOf(9.9), 0);
  EXPECT_EQ(ZoneOf(10), 1);
  EXPECT_EQ(ZoneOf(199.9), 1);
  EXPECT_EQ(ZoneOf(200), 2);
  EXPECT_EQ(ZoneOf(400), 3);
  EXPECT_EQ(ZoneOf(650), 3);
}

TEST(Zones, TargetsAreBalancedAndSeeded) {
  const auto targets = ZoneTargets(30, 5);
  ASSERT_EQ(targets.size(), 30u);
  for (int z = 1; z <= 3; ++z) EXPECT_EQ(std::count(targets.begin(), targets.end(), z), 10);
  EXPECT_EQ(ZoneTargets(30, 5), targets);
  EXPECT_NE(ZoneTargets(30, 6), targets);
}

TEST(Zones, PlanAimsEachCoilAtItsTarget) {
  const ZonePlan plan = PlanZoneTrials(9, 2);
  ASSERT_EQ(plan.trials.size(), 9u);
  const auto targets = ZoneTargets(9, 2);
  double end0 = 0, end1 = 0;
  for (const auto& p : plan.scenario.phases()) (p.channel() == 0 ? end0 : end1) += p.duration_s();
  EXPECT_NEAR(end0, end1, 1e-9);
  double previous_end = 0;
  for (const ZoneTrialPlan& t : plan.trials) {
    EXPECT_EQ(t.target_zone, targets[static_cast<std::size_t>(t.index)]);
    EXPECT_GE(t.activation, 0.65);
    EXPECT_LE(t.activation, 0.85);
    // Open loop: the planned rotation, at the speed the rig delivers (0.72 of the law's), lies
    // inside the target zone.
    const double speed_deg_s = 0.72 * 7.9 * (t.activation - 0.3) / 0.7 * 180 / 3.14159265358979;
    EXPECT_EQ(ZoneOf((t.coil_s - 0.02) * speed_deg_s), t.target_zone);
    EXPECT_GT(t.onset_s, previous_end);
    EXPECT_NEAR(t.stop_s, t.onset_s + 0.05 + t.coil_s + 0.05, 1e-9);
    previous_end = t.stop_s + 1.5 + t.uncoil_s;
  }
}

TEST(Zones, ReadsTheBandsLogAndNamesABadRow) {
  const std::string path = ::testing::TempDir() + "/tactors_test.csv";
  std::ofstream(path) << "t_s,tactor,event,intensity,cause\n"
                         "1798201876.565680,1,on,255,command\n"
                         "1798201876.785871,1,change,153,command\n";
  const auto events = ReadTactorLog(path);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].t_ns, 1798201876565680000LL);
  EXPECT_EQ(events[0].tactor, 1);
  EXPECT_EQ(events[0].event, "on");
  EXPECT_EQ(events[1].intensity, 153);
  std::ofstream(path, std::ios::app) << "garbage\n";
  try {
    ReadTactorLog(path);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path + ":4"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ReadTactorLog(path + ".missing"), std::runtime_error);
}

constexpr std::int64_t kZero = 1'800'000'000'000'000'000LL;
std::int64_t Ns(double s) { return kZero + static_cast<std::int64_t>(s * 1e9); }

TEST(Zones, AnalysisGivesLatencyOnsetsAndTheCountingAnswer) {
  ZoneTrialPlan p;
  p.target_zone = 2;
  p.onset_s = 10;
  p.stop_s = 11;
  // Coils at 300 deg/s from 10.0 s to 11.0 s (300 deg), then still; read every ms.
  std::vector<RotationSample> rotation;
  for (int ms = 9000; ms < 14000; ++ms) {
    const double t = ms / 1000.0;
    rotation.push_back({Ns(t), std::clamp((t - 10.0) * 300.0, 0.0, 300.0)});
  }
  const auto crossings = ReferenceCrossings(rotation);
  ASSERT_EQ(crossings.size(), 2u);
  EXPECT_EQ(crossings[0].zone, 1);
  EXPECT_NEAR(static_cast<double>(crossings[0].t_ns - Ns(10.0 + 10.0 / 300)) / 1e6, 0, 0.01);
  EXPECT_EQ(crossings[1].zone, 2);
  // Tactor 1 starts 3 ms after 10 deg, tactor 2 4 ms after 200 deg; a change is not an onset.
  std::vector<TactorEvent> tactors = {
      {crossings[0].t_ns + 3'000'000, 1, "on", 255},
      {crossings[0].t_ns + 203'000'000, 1, "change", 153},
      {crossings[1].t_ns + 4'000'000, 2, "on", 255},
  };
  const auto trials = AnalyzeZones({p}, kZero, rotation, tactors);
  ASSERT_EQ(trials.size(), 1u);
  const ZoneTrial& t = trials[0];
  EXPECT_TRUE(t.complete) << t.missing;
  EXPECT_EQ(t.actual_zone, 2);
  EXPECT_NEAR(t.stop_rotation_deg, 300, 1e-9);
  EXPECT_EQ(t.answer, 2);
  ASSERT_EQ(t.onset_latency_ms.size(), 2u);
  EXPECT_NEAR(t.onset_latency_ms[0], 3.0, 1e-6);
  EXPECT_NEAR(t.onset_latency_ms[1], 4.0, 1e-6);
  EXPECT_EQ(t.onsets_per_tactor, (std::vector<int>{1, 1, 0}));

  const nlohmann::json report = ZonesReport(trials);
  EXPECT_EQ(report["correct"], 1);
  EXPECT_EQ(report["on_target"], 1);
  EXPECT_EQ(report["latency_ms"]["border_200deg"]["n"], 1);
  EXPECT_NEAR(report["latency_ms"]["all"]["mean"].get<double>(), 3.5, 1e-6);
  EXPECT_EQ(report["confusion_actual_by_answer"][2][2], 1);

  // Without tactor 2's onset the trial is incomplete and names what is missing.
  tactors.pop_back();
  const auto missing = AnalyzeZones({p}, kZero, rotation, tactors);
  EXPECT_FALSE(missing[0].complete);
  EXPECT_EQ(missing[0].missing, "onset of tactor 2");
  EXPECT_EQ(missing[0].answer, 1);
}

}  // namespace
}  // namespace tentacle::experiment
