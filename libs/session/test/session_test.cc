// The session's measurement rules on scripted sample streams, its timeline from a scenario, the
// summary's JSON keys and the motor CSV, without a network.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include "tentacle/session/motor_log.h"
#include "tentacle/session/session_plan.h"
#include "tentacle/session/session_recorder.h"
#include "tentacle/session/summary_json.h"

namespace tentacle::session {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kT0 = 1'800'000'000'000'000'000;  // a CLOCK_REALTIME time zero
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

SessionSetup MakeSetup(bool object = true, bool calibrates = true) {
  SessionSetup setup;
  setup.scenario = "scripted";
  setup.user = "ada";
  setup.channels = 1;
  setup.calibrates = calibrates;
  setup.object_present = object;
  setup.contact_motor_deg = 350.0;
  return setup;
}

ActivationSample Activation(bool intention, std::int64_t origin_ns, bool calibrated = true) {
  return {intention, calibrated, origin_ns};
}

// A reading of the coiling servo at `t_ns`, with the goal written at `t_ns` from EMG `origin_ns`.
MotorSample Motor(std::int64_t t_ns, double goal_rad_s, double rotation_deg,
                  std::int64_t origin_ns = 0, std::uint32_t id = 1) {
  return {id,
          t_ns,
          t_ns,
          origin_ns,
          goal_rad_s,
          /*velocity_rad_s=*/0.0,
          /*current_ma=*/0.0,
          rotation_deg,
          /*stop_reason=*/0};
}

telemetry::ProcessHealth Health(const std::string& process, std::int64_t pid, std::uint64_t missed,
                                std::uint64_t lost) {
  telemetry::ProcessHealth h;
  h.process = process;
  h.pid = pid;
  telemetry::EndpointSnapshot e;
  e.topic = "tentacle/emg/envelope";
  e.role = telemetry::EndpointRole::kReader;
  e.deadline_missed_total = missed;
  e.samples_lost_total = lost;
  h.endpoints.push_back(e);
  return h;
}

TEST(SessionRecorder, NoSamplesGivesAnEmptySummary) {
  SessionRecorder rec(MakeSetup());
  const Summary s = rec.Summarize();
  EXPECT_EQ(s.calibration, "not finished");
  EXPECT_FALSE(s.ready);
  EXPECT_EQ(s.response_latency.count, 0u);
  EXPECT_EQ(s.response_latency.max_ms, 0.0);
  EXPECT_FALSE(s.contact_detection_delay_ms.has_value());
  EXPECT_EQ(s.false_contacts, 0);
  EXPECT_EQ(s.max_rotation_deg, 0.0);
  EXPECT_TRUE(s.zones_visited.empty());
  EXPECT_EQ(s.deadline_misses_steady_state, 0u);
  EXPECT_TRUE(s.misses_by_endpoint.empty());
  EXPECT_EQ(s.emg_to_bus_latency.count, 0u);
}

TEST(SessionRecorder, ResponseTrialTimedFromTheCrossingToTheFirstGoalOnTheBus) {
  SessionRecorder rec(MakeSetup());
  rec.OnMotor(Motor(kT0 + 10 * kMs, 0.0, 0.0));  // at rest: no trial
  rec.OnActivation(Activation(true, kT0 + 100 * kMs));
  rec.OnActivation(Activation(true, kT0 + 101 * kMs));  // still on: not a new crossing
  rec.OnMotor(Motor(kT0 + 99 * kMs, 1.0, 0.0));  // written before the crossing: not its answer
  rec.OnMotor(Motor(kT0 + 100 * kMs + 700'000, 1.0, 1.0, kT0 + 100 * kMs));
  rec.OnMotor(Motor(kT0 + 102 * kMs, 1.0, 2.0, kT0 + 101 * kMs));  // the same trial goes on
  // A second trial after the intention fell.
  rec.OnActivation(Activation(false, kT0 + 500 * kMs));
  rec.OnActivation(Activation(true, kT0 + 900 * kMs));
  rec.OnMotor(Motor(kT0 + 902 * kMs, -1.0, 2.0, kT0 + 900 * kMs));
  const Summary s = rec.Summarize();
  ASSERT_EQ(s.response_latency_trials_ms.size(), 2u);
  EXPECT_DOUBLE_EQ(s.response_latency_trials_ms[0], 0.7);
  EXPECT_DOUBLE_EQ(s.response_latency_trials_ms[1], 2.0);
  EXPECT_EQ(s.response_latency.count, 2u);
  EXPECT_DOUBLE_EQ(s.response_latency.p50_ms, 0.7);
  EXPECT_DOUBLE_EQ(s.response_latency.max_ms, 2.0);
  // EMG-to-bus over every non-zero goal with an origin.
  EXPECT_EQ(s.emg_to_bus_latency.count, 3u);
  EXPECT_DOUBLE_EQ(s.emg_to_bus_latency.p50_ms, 1.0);
  EXPECT_DOUBLE_EQ(s.emg_to_bus_latency.max_ms, 2.0);
}

TEST(SessionRecorder, UncalibratedCrossingsAndOtherMotorsAreNoTrials) {
  SessionRecorder rec(MakeSetup());
  rec.OnActivation(Activation(true, kT0 + 100 * kMs, /*calibrated=*/false));
  rec.OnMotor(Motor(kT0 + 101 * kMs, 1.0, 0.0));
  rec.OnActivation(Activation(false, kT0 + 200 * kMs));
  rec.OnActivation(Activation(true, kT0 + 300 * kMs));
  rec.OnMotor(Motor(kT0 + 301 * kMs, 1.0, 900.0, kT0 + 300 * kMs, /*id=*/2));
  const Summary s = rec.Summarize();
  EXPECT_EQ(s.response_latency.count, 0u);
  EXPECT_EQ(s.max_rotation_deg, 0.0) << "motor 2 is not the coiling servo";
}

TEST(SessionRecorder, ContactDelayFromReachingTheObjectToTheDetection) {
  SessionRecorder rec(MakeSetup());
  rec.OnMotor(Motor(kT0 + 1000 * kMs, 2.0, 349.0));
  rec.OnMotor(Motor(kT0 + 1002 * kMs, 2.0, 351.0));  // reaches the object, coiling
  rec.OnMotor(Motor(kT0 + 1004 * kMs, 2.0, 353.0));
  rec.OnContact({true, kT0 + 1037 * kMs});
  rec.OnContact({true, kT0 + 1090 * kMs});   // a later detection of the same contact
  rec.OnContact({false, kT0 + 1200 * kMs});  // a release is not a detection
  const Summary s = rec.Summarize();
  ASSERT_TRUE(s.contact_detection_delay_ms.has_value());
  EXPECT_DOUBLE_EQ(*s.contact_detection_delay_ms, 35.0);
  EXPECT_EQ(s.false_contacts, 0);
  EXPECT_DOUBLE_EQ(s.max_rotation_deg, 353.0);
}

TEST(SessionRecorder, DetectionBeforeTheObjectIsAFalseContact) {
  SessionRecorder rec(MakeSetup());
  rec.OnContact({true, kT0 + 500 * kMs});            // nothing touched yet
  rec.OnMotor(Motor(kT0 + 600 * kMs, 0.0, 400.0));   // past the object but not coiling
  rec.OnMotor(Motor(kT0 + 700 * kMs, -1.0, 400.0));  // uncoiling
  const Summary s = rec.Summarize();
  EXPECT_EQ(s.false_contacts, 1);
  EXPECT_FALSE(s.contact_detection_delay_ms.has_value()) << "a missed contact";
}

TEST(SessionRecorder, MissedContactAndNoObject) {
  SessionRecorder missed(MakeSetup());
  missed.OnMotor(Motor(kT0 + 600 * kMs, 2.0, 360.0));
  EXPECT_FALSE(missed.Summarize().contact_detection_delay_ms.has_value());

  SessionRecorder free_coil(MakeSetup(/*object=*/false));
  free_coil.OnMotor(Motor(kT0 + 600 * kMs, 2.0, 360.0));
  free_coil.OnContact({true, kT0 + 650 * kMs});
  const Summary s = free_coil.Summarize();
  EXPECT_FALSE(s.object_present);
  EXPECT_FALSE(s.contact_detection_delay_ms.has_value());
  EXPECT_EQ(s.false_contacts, 1);
}

// A reading of the coiling servo with its current.
MotorSample Loaded(std::int64_t t_ns, double goal_rad_s, double rotation_deg, double current_ma) {
  MotorSample m = Motor(t_ns, goal_rad_s, rotation_deg);
  m.current_ma = current_ma;
  return m;
}

TactorSample Cue(bool cue, std::int64_t ack_ns) {
  TactorSample t;
  t.count = 3;
  if (cue) t.intensity = {1.0F, 1.0F, 1.0F};
  t.contact_cue = cue;
  t.ack_time_ns = ack_ns;
  return t;
}

TEST(SessionRecorder, GripCurrentFromTheDetectionToTheUncoilMedianOverTheHold) {
  SessionRecorder rec(MakeSetup());
  rec.OnMotor(Loaded(kT0 + 1000 * kMs, 5.0, 351.0, 150.0));  // on the object
  rec.OnMotor(Loaded(kT0 + 1020 * kMs, 5.0, 358.0, 900.0));  // before the detection: not counted
  rec.OnContact({true, kT0 + 1030 * kMs});
  rec.OnMotor(Loaded(kT0 + 1040 * kMs, 2.0, 362.0, 300.0));  // squeezing
  rec.OnMotor(Loaded(kT0 + 1060 * kMs, 0.0, 365.0, 420.0));  // the squeeze stopped: the hold
  rec.OnMotor(Loaded(kT0 + 1080 * kMs, -0.3, 365.0, 360.0));
  rec.OnMotor(Loaded(kT0 + 1100 * kMs, 0.0, 364.0, 350.0));
  rec.OnMotor(Loaded(kT0 + 1120 * kMs, 0.4, 364.0, 345.0));  // a small squeeze again: still held
  rec.OnActivation({false, true, kT0 + 1130 * kMs, /*uncoil=*/true});  // release
  rec.OnMotor(Loaded(kT0 + 1140 * kMs, -4.0, 360.0, 1000.0));          // not counted
  const Summary s = rec.Summarize();
  ASSERT_TRUE(s.grip_current.has_value());
  EXPECT_DOUBLE_EQ(s.grip_current->max_ma, 420.0);
  ASSERT_TRUE(s.grip_current->steady_ma.has_value());
  EXPECT_DOUBLE_EQ(*s.grip_current->steady_ma, 350.0);  // median of 420, 360, 350, 345
}

TEST(SessionRecorder, NoGripWithoutATrueContact) {
  SessionRecorder rec(MakeSetup(/*object=*/false));
  rec.OnContact({true, kT0 + 100 * kMs});  // false: no object
  rec.OnMotor(Loaded(kT0 + 200 * kMs, 0.0, 100.0, 200.0));
  EXPECT_FALSE(rec.Summarize().grip_current.has_value());
}

TEST(SessionRecorder, CueLatencyFromTheDetectionToTheBandsFirstCueFrame) {
  SessionRecorder rec(MakeSetup());
  rec.OnTactors(Cue(false, kT0 + 900 * kMs));
  rec.OnContact({true, kT0 + 1000 * kMs});
  rec.OnTactors(Cue(false, kT0 + 1001 * kMs));  // a zone frame
  rec.OnTactors(Cue(true, kT0 + 1004 * kMs));   // the cue's first frame on the band
  rec.OnTactors(Cue(true, kT0 + 1104 * kMs));   // its gap and next pulse: the same cue
  rec.OnTactors(Cue(true, kT0 + 1204 * kMs));
  rec.OnTactors(Cue(false, kT0 + 1504 * kMs));  // the zones again
  rec.OnContact({true, kT0 + 2000 * kMs});      // a second detection: no new latency
  rec.OnTactors(Cue(true, kT0 + 2010 * kMs));   // a second cue
  rec.OnTactors(Cue(false, kT0 + 2500 * kMs));
  const Summary s = rec.Summarize();
  ASSERT_TRUE(s.contact_cue_latency_ms.has_value());
  EXPECT_DOUBLE_EQ(*s.contact_cue_latency_ms, 4.0);
  EXPECT_EQ(s.contact_cues, 2);
  EXPECT_EQ(s.max_active_tactors, 0) << "cue frames are not zone feedback";

  SessionRecorder silent(MakeSetup());
  silent.OnContact({true, kT0 + 1000 * kMs});
  silent.OnTactors(Cue(false, kT0 + 1010 * kMs));
  EXPECT_FALSE(silent.Summarize().contact_cue_latency_ms.has_value());
  EXPECT_EQ(silent.Summarize().contact_cues, 0);
}

// The band's acknowledgement of the cue reached the session before the detection did (two
// topics, two paths; seen once in 20 CI trials, where it read as a 67 ms latency): the cue frame
// acknowledged 0.4 ms after the detection counts, not the next pulse.
TEST(SessionRecorder, CueAcknowledgedBeforeTheDetectionArrivedStillCounts) {
  SessionRecorder rec(MakeSetup());
  rec.OnTactors(Cue(true, kT0 + 900 * kMs));  // a cue before this detection: not its own
  rec.OnTactors(Cue(false, kT0 + 950 * kMs));
  rec.OnTactors(Cue(true, kT0 + 1000 * kMs + 400'000));
  rec.OnContact({true, kT0 + 1000 * kMs});
  rec.OnTactors(Cue(true, kT0 + 1066 * kMs));
  const Summary s = rec.Summarize();
  ASSERT_TRUE(s.contact_cue_latency_ms.has_value());
  EXPECT_NEAR(*s.contact_cue_latency_ms, 0.4, 1e-9);
}

TEST(SessionRecorder, OverloadsCountEachServoShuttingDownOnce) {
  SessionRecorder rec(MakeSetup());
  MotorSample m = Motor(kT0 + 100 * kMs, 0.0, 600.0);
  m.hardware_error = 0x20;
  rec.OnMotor(m);
  rec.OnMotor(m);  // still in shutdown: the same overload
  m.motor_id = 2;
  m.hardware_error = 0x24;  // the other servo, overload with overheating
  rec.OnMotor(m);
  m.hardware_error = 0x04;  // overheating alone is no overload
  m.motor_id = 1;
  rec.OnMotor(m);
  m.hardware_error = 0x20;  // back in overload after a reboot
  rec.OnMotor(m);
  EXPECT_EQ(rec.Summarize().servo_overloads, 3);
}

TEST(SessionRecorder, NonFiniteValuesAreNoMotionAndNoRotation) {
  SessionRecorder rec(MakeSetup());
  rec.OnActivation(Activation(true, kT0 + 100 * kMs));
  rec.OnMotor(Motor(kT0 + 101 * kMs, kNaN, kNaN, kT0 + 100 * kMs));
  rec.OnMotor(Motor(kT0 + 102 * kMs, 2.0, 10.0));
  rec.OnMotor(Motor(kT0 + 103 * kMs, 2.0, kNaN));
  TactorSample tactors;
  tactors.count = 2;
  tactors.intensity = {std::nanf(""), 0.5F};
  rec.OnTactors(tactors);
  const Summary s = rec.Summarize();
  ASSERT_EQ(s.response_latency_trials_ms.size(), 1u) << "the NaN goal is not the answer";
  EXPECT_DOUBLE_EQ(s.response_latency_trials_ms[0], 2.0);
  EXPECT_EQ(s.emg_to_bus_latency.count, 0u);
  EXPECT_DOUBLE_EQ(s.max_rotation_deg, 10.0);
  EXPECT_EQ(s.max_active_tactors, 1);
  EXPECT_FALSE(std::isnan(s.response_latency.p99_ms));
}

TEST(SessionRecorder, ZonesAscendingAndMostTactorsAtOnce) {
  SessionRecorder rec(MakeSetup());
  for (int zone : {0, 1, 1, 3, 2, 0}) rec.OnTentacleZone(zone);
  TactorSample t;
  t.count = 3;
  t.intensity = {0.2F, 0.0F, 0.9F};
  rec.OnTactors(t);
  t.intensity = {0.2F, 0.1F, 0.9F};
  rec.OnTactors(t);
  t.intensity = {0.0F, 0.0F, 0.0F};
  rec.OnTactors(t);
  t.count = 99;  // more than the message carries: only the first kMaxTactors count
  t.intensity.fill(1.0F);
  rec.OnTactors(t);
  const Summary s = rec.Summarize();
  EXPECT_EQ(s.zones_visited, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(s.max_active_tactors, 8);
}

TEST(SessionRecorder, MissesAndLossesCountFromSteadyStateLossesAlsoFromStartup) {
  SessionRecorder rec(MakeSetup());
  rec.OnHealth(Health("sensing", 10, /*missed=*/4, /*lost=*/200));  // start-up
  rec.OnHealth(Health("control", 20, 0, 0));
  rec.BeginSteadyState();
  rec.OnHealth(Health("sensing", 10, 6, 203));  // 2 misses, 3 lost in steady state
  rec.OnHealth(Health("control", 20, 0, 0));
  const Summary s = rec.Summarize();
  EXPECT_EQ(s.deadline_misses_steady_state, 2u);
  EXPECT_EQ(s.samples_lost_steady_state, 3u);
  EXPECT_EQ(s.samples_lost_including_startup, 203u);
  ASSERT_EQ(s.misses_by_endpoint.size(), 1u);
  EXPECT_EQ(s.misses_by_endpoint[0].process, "sensing");
  EXPECT_EQ(s.misses_by_endpoint[0].topic, "tentacle/emg/envelope");
  EXPECT_EQ(s.misses_by_endpoint[0].deadline_misses_steady_state, 2u);
  EXPECT_EQ(s.misses_by_endpoint[0].samples_lost_steady_state, 3u);
  EXPECT_EQ(s.misses_by_endpoint[0].samples_lost_total, 203u);
}

TEST(SessionRecorder, ObserversMissesAndLossesAreApartFromTheLoops) {
  SessionSetup setup = MakeSetup();
  setup.observers = {"record"};
  SessionRecorder rec(setup);
  rec.OnHealth(Health("record", 40, 1, 1));
  rec.OnHealth(Health("control", 20, 0, 0));
  rec.BeginSteadyState();
  rec.OnHealth(Health("record", 40, 5, 31));  // 4 misses, 30 lost while the loop kept time
  rec.OnHealth(Health("control", 20, 1, 0));
  const Summary s = rec.Summarize();
  EXPECT_EQ(s.deadline_misses_steady_state, 1u);
  EXPECT_EQ(s.samples_lost_steady_state, 0u);
  EXPECT_EQ(s.observer_deadline_misses_steady_state, 4u);
  EXPECT_EQ(s.observer_samples_lost_steady_state, 30u);
  ASSERT_EQ(s.misses_by_endpoint.size(), 2u) << "an observer's misses still say where";
  EXPECT_EQ(s.misses_by_endpoint[1].process, "record");
}

TEST(SessionRecorder, StartupLossesAloneAreListedButNotSteadyState) {
  SessionRecorder rec(MakeSetup());
  rec.OnHealth(Health("sensing", 10, 5, 7));
  rec.BeginSteadyState();
  const Summary s = rec.Summarize();
  EXPECT_EQ(s.deadline_misses_steady_state, 0u);
  EXPECT_EQ(s.samples_lost_steady_state, 0u);
  EXPECT_EQ(s.samples_lost_including_startup, 7u);
  ASSERT_EQ(s.misses_by_endpoint.size(), 1u) << "a loss at start-up says where";
  EXPECT_EQ(s.misses_by_endpoint[0].deadline_misses_steady_state, 0u);
}

TEST(SessionRecorder, RestartedOrLateProcessCountsFromZero) {
  SessionRecorder rec(MakeSetup());
  rec.OnHealth(Health("control", 20, 9, 9));
  rec.BeginSteadyState();
  rec.OnHealth(Health("control", 21, 1, 2));  // a new pid: restarted in steady state
  rec.OnHealth(Health("haptics", 30, 3, 0));  // first report after the start
  const Summary s = rec.Summarize();
  EXPECT_EQ(s.deadline_misses_steady_state, 4u);
  EXPECT_EQ(s.samples_lost_steady_state, 2u);
  ASSERT_EQ(s.misses_by_endpoint.size(), 2u);
  EXPECT_EQ(s.misses_by_endpoint[0].process, "control");  // by name
  EXPECT_EQ(s.misses_by_endpoint[1].process, "haptics");
}

TEST(SessionRecorder, CountersThatWentBackDoNotUnderflow) {
  SessionRecorder rec(MakeSetup());
  rec.OnHealth(Health("sensing", 10, 9, 9));
  rec.BeginSteadyState();
  rec.OnHealth(Health("sensing", 10, 3, 3));
  const Summary s = rec.Summarize();
  EXPECT_EQ(s.deadline_misses_steady_state, 0u);
  EXPECT_EQ(s.samples_lost_steady_state, 0u);
}

TEST(SessionRecorder, CalibrationAcceptedRejectedOrNotFinished) {
  SessionSetup two = MakeSetup();
  two.channels = 2;
  SessionRecorder accepted(two);
  accepted.OnCalibration({CalibrationPhase::kDone, 0, "ada", false, ""});
  accepted.OnCalibration({CalibrationPhase::kDone, 1, "ada", true, ""});
  EXPECT_EQ(accepted.Summarize().calibration, "accepted");
  EXPECT_TRUE(accepted.Summarize().ready);

  SessionRecorder rejected(two);
  rejected.OnCalibration({CalibrationPhase::kDone, 0, "ada", false, ""});
  rejected.OnCalibration({CalibrationPhase::kRejected, 1, "ada", false, "too little margin"});
  const Summary s = rejected.Summarize();
  EXPECT_EQ(s.calibration, "rejected");
  EXPECT_EQ(s.calibration_reason, "channel 1: too little margin");
  EXPECT_FALSE(s.ready);

  SessionRecorder half(two);
  half.OnCalibration({CalibrationPhase::kDone, 0, "ada", false, ""});
  half.OnCalibration({CalibrationPhase::kDone, 0, "ada", false, ""});  // the same channel again
  EXPECT_EQ(half.Summarize().calibration, "not finished");
}

TEST(SessionRecorder, StoredProfilesOfTheUserOnly) {
  SessionRecorder rec(MakeSetup(true, /*calibrates=*/false));
  rec.OnCalibration({CalibrationPhase::kIdle, 0, "bob", true, ""});  // another user
  EXPECT_FALSE(rec.profile_ready());
  rec.OnCalibration({CalibrationPhase::kIdle, 0, "ada", false, "no usable profile of ada"});
  EXPECT_EQ(rec.load_reason(), "no usable profile of ada");
  Summary s = rec.Summarize();
  EXPECT_EQ(s.calibration, "no profile");
  EXPECT_EQ(s.calibration_reason, "no usable profile of ada");
  EXPECT_FALSE(s.ready);
  rec.OnCalibration({CalibrationPhase::kIdle, 0, "ada", true, ""});
  s = rec.Summarize();
  EXPECT_EQ(s.calibration, "stored profile");
  EXPECT_TRUE(s.ready);
  rec.ResetProfileReady();
  EXPECT_FALSE(rec.profile_ready());
}

TEST(SessionRecorder, HasReported) {
  SessionRecorder rec(MakeSetup());
  EXPECT_FALSE(rec.HasReported("sensing"));
  rec.OnHealth(Health("sensing", 1, 0, 0));
  EXPECT_TRUE(rec.HasReported("sensing"));
}

TEST(SummaryJson, KeysAndValuesTheToolsRead) {
  SessionRecorder rec(MakeSetup());
  rec.OnActivation(Activation(true, kT0));
  rec.OnMotor(Motor(kT0 + 2 * kMs, 2.0, 360.0, kT0));
  rec.OnContact({true, kT0 + 40 * kMs});
  rec.OnTentacleZone(2);
  rec.OnHealth(Health("sensing", 1, 0, 5));
  rec.OnCalibration({CalibrationPhase::kDone, 0, "ada", true, ""});
  const nlohmann::json j = ToJson(rec.Summarize());
  EXPECT_EQ(j["scenario"], "scripted");
  EXPECT_EQ(j["calibration"], "accepted");
  EXPECT_FALSE(j.contains("calibration_reason"));
  EXPECT_EQ(j["response_latency_ms"]["trials"], 1);
  EXPECT_DOUBLE_EQ(j["response_latency_ms"]["max"].get<double>(), 2.0);
  EXPECT_EQ(j["response_latency_trials_ms"], nlohmann::json::array({2.0}));
  EXPECT_EQ(j["object_present"], true);
  EXPECT_EQ(j["contact_detected"], true);
  EXPECT_DOUBLE_EQ(j["contact_detection_delay_ms"].get<double>(), 38.0);
  EXPECT_EQ(j["false_contacts"], 0);
  EXPECT_DOUBLE_EQ(j["max_rotation_deg"].get<double>(), 360.0);
  EXPECT_EQ(j["zones_visited"], nlohmann::json::array({2}));
  EXPECT_EQ(j["max_active_tactors"], 0);
  EXPECT_EQ(j["deadline_misses_steady_state"], 0);
  EXPECT_EQ(j["samples_lost"], 5);  // no BeginSteadyState: everything is steady state
  EXPECT_EQ(j["samples_lost_including_startup"], 5);
  EXPECT_EQ(j["misses_by_endpoint"],
            nlohmann::json::parse(R"([{"process":"sensing","topic":"tentacle/emg/envelope",
              "role":"reader","deadline_misses_steady_state":0,"samples_lost_steady_state":5,
              "samples_lost_total":5}])"));
  EXPECT_EQ(j["emg_to_bus_latency_ms"]["samples"], 1);
  EXPECT_DOUBLE_EQ(j["emg_to_bus_latency_ms"]["p99"].get<double>(), 2.0);
  EXPECT_TRUE(j["contact_cue_latency_ms"].is_null());
  EXPECT_EQ(j["contact_cues"], 0);
  EXPECT_DOUBLE_EQ(j["grip_current_ma"]["max"].get<double>(), 0.0);
  EXPECT_TRUE(j["grip_current_ma"]["steady"].is_null()) << "the squeeze never stopped";
  EXPECT_EQ(j["servo_overloads"], 0);
  EXPECT_EQ(j["observers"],
            nlohmann::json::parse(R"({"deadline_misses_steady_state":0,"samples_lost":0})"));
  EXPECT_EQ(j.size(), 21u) << j.dump();

  const nlohmann::json none = ToJson(SessionRecorder(MakeSetup()).Summarize());
  EXPECT_TRUE(none["contact_detection_delay_ms"].is_null());
  EXPECT_TRUE(none["grip_current_ma"].is_null());
  EXPECT_EQ(none["contact_detected"], false);
  EXPECT_TRUE(none["misses_by_endpoint"].is_array());
  EXPECT_TRUE(none["response_latency_trials_ms"].is_array());
  EXPECT_TRUE(none["zones_visited"].is_array());
}

TEST(SessionPlan, CalibrationOfEachChannelInTurnThenSteadyState) {
  config::Scenario scenario;
  scenario.set_calibration_rest_s(3.0);
  scenario.set_calibration_mvc_s(2.0);
  scenario.mutable_emg()->set_channel_count(2);
  const std::uint32_t channels[] = {0, 0, 1, 1, 0};
  const double durations_s[] = {3.0, 2.0, 3.0, 2.0, 6.0};
  for (int i = 0; i < 5; ++i) {
    auto* phase = scenario.add_phases();
    phase->set_channel(channels[i]);
    phase->set_duration_s(durations_s[i]);
  }
  const SessionPlan plan = PlanSession(scenario, kT0);
  EXPECT_DOUBLE_EQ(plan.duration_s, 11.0);  // channel 0: 3 + 2 + 6
  EXPECT_EQ(plan.channels, 2);
  EXPECT_TRUE(plan.calibrates);
  ASSERT_EQ(plan.calibrations.size(), 2u);
  EXPECT_EQ(plan.calibrations[0].channel, 0u);
  EXPECT_EQ(plan.calibrations[0].request_at_ns, kT0 + 200 * kMs);
  EXPECT_EQ(plan.calibrations[1].channel, 1u);
  EXPECT_EQ(plan.calibrations[1].request_at_ns, kT0 + 5200 * kMs);
  EXPECT_DOUBLE_EQ(plan.calibrations[1].rest_duration_s, 2.6);
  EXPECT_DOUBLE_EQ(plan.calibrations[1].contraction_duration_s, 2.0);
  EXPECT_EQ(plan.steady_state_at_ns, kT0 + 11'000 * kMs);  // 2 x (3 + 2) + 1 s
  EXPECT_EQ(plan.end_at_ns, kT0 + 12'000 * kMs);
}

TEST(SessionPlan, WithoutCalibrationPhasesTheStoredProfiles) {
  config::Scenario scenario;
  scenario.add_phases()->set_duration_s(4.0);
  scenario.mutable_emg()->set_channel_count(0);  // at least one channel
  const SessionPlan plan = PlanSession(scenario, kT0);
  EXPECT_FALSE(plan.calibrates);
  EXPECT_TRUE(plan.calibrations.empty());
  EXPECT_EQ(plan.channels, 1);
  EXPECT_EQ(plan.steady_state_at_ns, kT0 + 1000 * kMs);
  EXPECT_EQ(plan.end_at_ns, kT0 + 5000 * kMs);
  EXPECT_EQ(PlanSession(config::Scenario(), kT0).end_at_ns, kT0 + 1000 * kMs);  // no phases
}

TEST(MotorLog, OneRowPerNewReadingOfTheCoilingServo) {
  const std::string path = ::testing::TempDir() + "/session_motor_log.csv";
  {
    MotorLog log(kT0, 1);
    log.Record(Motor(kT0, 1.0, 1.0));  // not open yet: nothing
    ASSERT_TRUE(log.Open(path));
    MotorSample m = Motor(kT0 + 1500 * kMs, 1.25, 12.5);
    m.current_ma = 80.7;
    m.velocity_rad_s = 1.2;
    m.stop_reason = 0;
    log.Record(m);
    log.Record(m);                                        // the same reading repeated
    log.Record(Motor(kT0 + 1600 * kMs, 1.0, 1.0, 0, 2));  // the other servo
    m.bus_time_ns += 2 * kMs;
    m.goal_velocity_rad_s = 0.0;
    m.stop_reason = 6;
    log.Record(m);
  }
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(),
            "t_s,current_ma,velocity,rotation_deg,stop_reason,present_velocity\n"
            "1.500000,80.70,1.2500,12.50,0,1.2000\n"
            "1.502000,80.70,0.0000,12.50,6,1.2000\n");
  MotorLog bad(kT0, 1);
  EXPECT_FALSE(bad.Open(::testing::TempDir() + "/no/such/dir/motor.csv"));
}

}  // namespace
}  // namespace tentacle::session
