// DashboardModel: each topic's samples become the frame's series and state, once; the mirrored
// detector draws its slope and threshold and reaches "detected" on a contact-like current; a
// contact and the health go out once; Clear() forgets everything.
#include "tentacle/dashboard/model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

namespace tentacle::dashboard {
namespace {

constexpr std::int64_t kT0 = 1'700'000'000'000'000'000LL;  // a Unix time, ns
constexpr std::int64_t kMs = 1'000'000;

msg::EmgFrame Frame(std::int64_t t_ns, std::uint16_t ch0, std::uint16_t ch1) {
  msg::EmgFrame f;
  f.header().origin_time_ns(t_ns);
  f.header().source_time_ns(t_ns);
  f.sample_rate_hz(1000);
  f.channel_count(2);
  f.samples_per_channel(1);
  f.adc_bits(12);
  f.samples_raw()[0] = ch0;
  f.samples_raw()[1] = ch1;
  return f;
}

msg::MotorState Motor(std::uint8_t id, std::int64_t t_ns, double current_ma, double goal) {
  msg::MotorState m;
  m.motor_id(id);
  m.header().source_time_ns(t_ns);
  m.bus_time_ns(t_ns);
  m.current_ma(static_cast<float>(current_ma));
  m.goal_velocity_rad_s(static_cast<float>(goal));
  m.velocity_rad_s(static_cast<float>(goal));
  m.lifecycle(msg::ACTUATOR_ACTIVE);
  m.stop_reason(goal == 0 ? msg::STOP_NO_COMMAND : msg::STOP_NONE);
  return m;
}

double Now(std::int64_t t_ns) { return static_cast<double>(t_ns) / 1e9; }

TEST(DashboardModel, EmgEnvelopeAndActivationBecomeSeriesAndStateOnce) {
  DashboardModel model;
  for (int i = 0; i < 100; ++i) {
    const std::int64_t t = kT0 + i * kMs;
    model.OnEmgFrame(Frame(t, static_cast<std::uint16_t>(2048 + (i % 2 ? 300 : -300)), 2048));
    msg::EmgEnvelope e;
    e.header().origin_time_ns(t);
    e.channel_count(2);
    e.envelope()[0] = 50.0F;
    e.envelope()[1] = 3.0F;
    model.OnEnvelope(e);
    msg::Activation a;
    a.header().source_time_ns(t);
    a.channel_count(2);
    a.activation()[0] = i < 50 ? 0.1F : 0.6F;
    a.threshold(0.3F);
    a.intention(i >= 50);
    a.direction(i >= 50 ? msg::DIRECTION_COIL : msg::DIRECTION_NONE);
    a.calibrated(true);
    model.OnActivation(a);
  }
  const nlohmann::json f = model.TakeFrame(Now(kT0 + 200 * kMs));
  const auto& s = f["series"];
  ASSERT_TRUE(s.contains("emg.raw.0"));
  ASSERT_TRUE(s.contains("emg.raw.1"));
  ASSERT_TRUE(s.contains("emg.envelope.0"));
  ASSERT_TRUE(s.contains("activation.0"));
  ASSERT_TRUE(s.contains("intention"));
  // 100 ms in 10 ms buckets: 2 points each, the raw signal's +-300 kept.
  EXPECT_EQ(s["emg.raw.0"]["t"].size(), 20u);
  double lo = 1e9, hi = -1e9;
  for (double v : s["emg.raw.0"]["v"]) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  EXPECT_DOUBLE_EQ(lo, 1748.0);
  EXPECT_DOUBLE_EQ(hi, 2348.0);
  EXPECT_DOUBLE_EQ(s["intention"]["v"].back().get<double>(), 1.0);
  EXPECT_EQ(f["state"]["emg"]["channels"], 2);
  EXPECT_EQ(f["state"]["activation"]["intention"], true);
  EXPECT_EQ(f["state"]["activation"]["direction"], "coil");
  EXPECT_NEAR(f["state"]["activation"]["threshold"].get<double>(), 0.3, 1e-6);
  EXPECT_FALSE(f.contains("health"));
  // Nothing new: no series, the state stays.
  const nlohmann::json again = model.TakeFrame(Now(kT0 + 300 * kMs));
  EXPECT_TRUE(again["series"].empty());
  EXPECT_EQ(again["state"]["activation"]["intention"], true);
  EXPECT_EQ(model.counts().at("emg_raw"), 100u);
}

TEST(DashboardModel, MirroredDetectorDrawsSlopeAndThresholdAndSeesTheContact) {
  ModelOptions options;
  options.detector = detection::ContactDetectorConfig{};
  DashboardModel model(options);
  // 500 Hz: idle 0.2 s, then a coiling motion whose current is flat with a little ripple for
  // 1.6 s (settling, baseline, armed), then rises at 3 A/s as against an object.
  std::int64_t t = kT0;
  bool saw_slope = false;
  for (int i = 0; i < 1200; ++i, t += 2 * kMs) {
    const double s = i * 0.002;
    const double goal = s < 0.2 ? 0.0 : 2.0;
    double current = 120.0 + 2.0 * std::sin(i * 0.7);
    if (s > 1.8) current += 3000.0 * (s - 1.8);
    model.OnMotorState(Motor(1, t, current, goal));
    model.OnMotorState(Motor(2, t, 80.0, -goal));
    if (i % 20 == 0) {
      const nlohmann::json f = model.TakeFrame(Now(t));
      if (f["series"].contains("motor.1.slope")) {
        saw_slope = true;
        EXPECT_TRUE(f["series"].contains("motor.1.threshold"));
      }
      EXPECT_FALSE(f["series"].contains("motor.2.slope"));  // not a watched servo
    }
  }
  const nlohmann::json f = model.TakeFrame(Now(t));
  EXPECT_TRUE(saw_slope);
  EXPECT_EQ(f["state"]["motors"]["1"]["detector"]["phase"], "detected");
  EXPECT_FALSE(f["state"]["motors"]["2"].contains("detector"));
  EXPECT_EQ(f["state"]["motors"]["2"]["lifecycle"], "active");
}

TEST(DashboardModel, ContactsAndHealthGoOutOnceShapeAndTactorsStay) {
  DashboardModel model;
  msg::ContactEvent c;
  c.kind(msg::CONTACT_DETECTED);
  c.motor_id(1);
  c.detection_time_ns(kT0);
  c.slope_ma_s(900.0F);
  c.threshold_ma_s(400.0F);
  c.motor_rotation_deg(320.0F);
  model.OnContact(c);
  msg::TentacleState shape;
  shape.point_count(3);
  shape.x_mm()[2] = 123.45F;
  shape.zone(2);
  shape.zone_count(3);
  shape.motor_rotation_deg(320.0F);
  model.OnTentacleState(shape);
  msg::TactorState tactors;
  tactors.tactor_count(3);
  tactors.intensity()[0] = 1.0F;
  tactors.intensity()[1] = 0.5F;
  tactors.band_connected(true);
  model.OnTactorState(tactors);
  msg::CalibrationState cal;
  cal.phase(msg::PHASE_DONE);
  cal.user("sim");
  cal.ready(true);
  model.OnCalibrationState(cal);
  model.SetHealth({{"processes", nlohmann::json::array({{{"process", "sensing"}}})}});

  const nlohmann::json f = model.TakeFrame(Now(kT0));
  ASSERT_EQ(f["contacts"].size(), 1u);
  EXPECT_EQ(f["contacts"][0]["kind"], "detected");
  EXPECT_NEAR(f["contacts"][0]["rotation_deg"].get<double>(), 320.0, 1e-3);
  EXPECT_NEAR(f["state"]["shape"]["x_mm"][2].get<double>(), 123.5, 1e-9);
  EXPECT_EQ(f["state"]["tactors"]["zone"], 2);
  EXPECT_EQ(f["state"]["tactors"]["intensity"].size(), 3u);
  EXPECT_EQ(f["state"]["calibration"]["phase"], "done");
  EXPECT_EQ(f["state"]["calibration"]["ready"], true);
  EXPECT_EQ(f["health"]["processes"][0]["process"], "sensing");

  const nlohmann::json next = model.TakeFrame(Now(kT0 + kMs));
  EXPECT_TRUE(next["contacts"].empty());
  EXPECT_FALSE(next.contains("health"));
  EXPECT_EQ(next["state"]["last_contact"]["motor"], 1);

  model.Clear();
  const nlohmann::json cleared = model.TakeFrame(Now(kT0 + 2 * kMs));
  EXPECT_TRUE(cleared["state"].empty());
}

TEST(DashboardModel, IgnoresAnEmgFrameThatDoesNotAddUp) {
  DashboardModel model;
  msg::EmgFrame bad = Frame(kT0, 1, 2);
  bad.channel_count(16);
  bad.samples_per_channel(8);  // 128 values in a frame of 64
  model.OnEmgFrame(bad);
  bad = Frame(kT0, 1, 2);
  bad.sample_rate_hz(0);
  model.OnEmgFrame(bad);
  EXPECT_TRUE(model.TakeFrame(Now(kT0 + 100 * kMs))["series"].empty());
}

}  // namespace
}  // namespace tentacle::dashboard
