// Unit tests of the control law: intention threshold and hysteresis, the proportional map,
// two- and one-channel direction, the travel limits and the settings schema.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>

#include "expect_invalid.h"
#include "tentacle/config/text_config.h"
#include "tentacle/control/intention.h"
#include "tentacle/control/travel_limits.h"
#include "tentacle/control/velocity_law.h"
#include "tentacle/control/velocity_law_settings.h"

namespace tentacle::control {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kVmax = kDefaultMaxVelocity_rad_s;
constexpr double kDt_s = 0.001;  // 1 kHz control loop

using tentacle::testing::ExpectInvalid;

// Transitions of the detector's output while it is fed 0.3 +- 0.02 (seeded uniform noise).
int TransitionsOnDitheringSignal(float hysteresis) {
  IntentionConfig config;
  config.hysteresis = hysteresis;
  IntentionDetector detector(config);
  std::mt19937 engine(1234);
  std::uniform_real_distribution<float> dither(-0.02f, 0.02f);
  bool last = false;
  int transitions = 0;
  for (int i = 0; i < 5000; ++i) {
    const bool now = detector.Update(0.3f + dither(engine));
    transitions += now != last ? 1 : 0;
    last = now;
  }
  return transitions;
}

TEST(Intention, ThresholdAndReleaseHysteresis) {
  IntentionDetector detector;  // defaults: 0.3, hysteresis 0.05
  EXPECT_FALSE(detector.Update(0.0f));
  EXPECT_FALSE(detector.Update(0.29f));
  EXPECT_TRUE(detector.Update(0.3f));
  EXPECT_TRUE(detector.Update(0.26f));  // inside the band: still intended
  EXPECT_TRUE(detector.Update(0.25f));
  EXPECT_FALSE(detector.Update(0.249f));
  EXPECT_FALSE(detector.Update(0.29f));  // must reach the threshold again
  EXPECT_TRUE(detector.Update(0.31f));
  EXPECT_FALSE(detector.Update(kNaN));  // NaN ends an intention
  EXPECT_FALSE(detector.Update(kNaN));
}

TEST(Intention, PlainThresholdWithoutHysteresis) {
  IntentionConfig config;
  config.hysteresis = 0.0f;
  IntentionDetector detector(config);
  EXPECT_TRUE(detector.Update(0.3f));
  EXPECT_FALSE(detector.Update(0.2999f));
}

TEST(Intention, NoChatterOnASignalDitheringAroundTheThreshold) {
  EXPECT_LE(TransitionsOnDitheringSignal(0.05f), 1);
  // Without hysteresis the same signal chatters: the property above is not trivially true.
  EXPECT_GT(TransitionsOnDitheringSignal(0.0f), 100);
}

TEST(Intention, BadConfigNamesTheField) {
  const auto with = [](float threshold, float hysteresis) {
    return [threshold, hysteresis] {
      IntentionConfig config;
      config.threshold = threshold;
      config.hysteresis = hysteresis;
      IntentionDetector detector(config);
    };
  };
  ExpectInvalid(with(0.0f, 0.0f), "threshold");
  ExpectInvalid(with(1.0f, 0.0f), "threshold");
  ExpectInvalid(with(kNaN, 0.0f), "threshold");
  ExpectInvalid(with(-0.1f, 0.0f), "threshold");
  ExpectInvalid(with(0.3f, -0.01f), "hysteresis");
  ExpectInvalid(with(0.3f, 0.3f), "hysteresis");  // could never release
  ExpectInvalid(with(0.3f, 0.4f), "hysteresis");
  ExpectInvalid(with(0.3f, kNaN), "hysteresis");
  EXPECT_TRUE(IntentionConfig{}.Validate().empty());
}

TEST(ProportionalSpeed, EndpointsAndLinearBetween) {
  EXPECT_FLOAT_EQ(ProportionalSpeed(0.3f, 0.3f, kVmax), 0.0f);
  EXPECT_FLOAT_EQ(ProportionalSpeed(1.0f, 0.3f, kVmax), kVmax);
  EXPECT_FLOAT_EQ(ProportionalSpeed(0.65f, 0.3f, kVmax), kVmax / 2.0f);
  EXPECT_FLOAT_EQ(ProportionalSpeed(0.475f, 0.3f, kVmax), kVmax / 4.0f);
  EXPECT_FLOAT_EQ(ProportionalSpeed(0.1f, 0.3f, kVmax), 0.0f);
  EXPECT_FLOAT_EQ(ProportionalSpeed(1.5f, 0.3f, kVmax), kVmax);
  EXPECT_FLOAT_EQ(ProportionalSpeed(kNaN, 0.3f, kVmax), 0.0f);
  for (int i = 0; i <= 70; ++i) {
    const float activation = 0.3f + 0.01f * static_cast<float>(i);
    EXPECT_NEAR(ProportionalSpeed(activation, 0.3f, kVmax), kVmax * (activation - 0.3f) / 0.7f,
                1e-5f);
  }
}

TEST(VelocityLaw, DefaultsAreThePaperAndTheServo) {
  const VelocityLawConfig config;
  EXPECT_EQ(config.mode, ChannelMode::kOneChannel);
  EXPECT_FLOAT_EQ(config.intention.threshold, 0.3f);
  EXPECT_DOUBLE_EQ(config.limits.max_coil_rotation_deg, 600.0);
  EXPECT_DOUBLE_EQ(config.limits.extended_rotation_deg, 0.0);
  // Within the servo's default Velocity Limit of 330 units of 0.229 rpm, and within a unit of it.
  const double unit_rad_s = 0.229 * 2.0 * M_PI / 60.0;
  EXPECT_LE(static_cast<double>(config.max_velocity_rad_s), 330.0 * unit_rad_s);
  EXPECT_GE(static_cast<double>(config.max_velocity_rad_s), 329.0 * unit_rad_s);
  EXPECT_LE(std::lround(static_cast<double>(config.max_velocity_rad_s) / unit_rad_s), 330);
  EXPECT_TRUE(config.Validate().empty()) << config.Validate();
}

VelocityLawConfig TwoChannel() {
  VelocityLawConfig config;
  config.mode = ChannelMode::kTwoChannel;
  return config;
}

VelocityInput Input(double time_s, float coil, float uncoil = 0.0f, double rotation_deg = 300.0) {
  VelocityInput input;
  input.time_s = time_s;
  input.activation = {coil, uncoil};
  input.rotation_deg = rotation_deg;
  return input;
}

TEST(TwoChannel, EachChannelDrivesOneDirection) {
  VelocityLaw law(TwoChannel());
  VelocityOutput out = law.Update(Input(0.0, 0.65f, 0.0f));
  EXPECT_EQ(out.direction, Direction::kCoil);
  EXPECT_FLOAT_EQ(out.velocity_rad_s, kVmax / 2.0f);
  EXPECT_FLOAT_EQ(out.activation, 0.65f);
  EXPECT_TRUE(out.intention);
  out = law.Update(Input(0.001, 0.0f, 0.0f));
  EXPECT_EQ(out.direction, Direction::kNone);
  EXPECT_FLOAT_EQ(out.velocity_rad_s, 0.0f);
  out = law.Update(Input(0.002, 0.1f, 1.0f));
  EXPECT_EQ(out.direction, Direction::kUncoil);
  EXPECT_FLOAT_EQ(out.velocity_rad_s, -kVmax);
  out = law.Update(Input(0.003, 0.2f, 0.2f));  // below the release level
  EXPECT_FLOAT_EQ(out.velocity_rad_s, 0.0f);
  EXPECT_FALSE(out.intention);
}

TEST(TwoChannel, CoContractionStopsAndLatchesUntilBothRelax) {
  VelocityLaw law(TwoChannel());
  EXPECT_GT(law.Update(Input(0.000, 0.8f, 0.0f)).velocity_rad_s, 0.0f);
  VelocityOutput out = law.Update(Input(0.001, 0.8f, 0.7f));
  EXPECT_TRUE(out.co_contraction);
  EXPECT_EQ(out.direction, Direction::kNone);
  EXPECT_FLOAT_EQ(out.velocity_rad_s, 0.0f);
  // The uncoil muscle relaxes first: the coil muscle alone must not move the tentacle yet.
  out = law.Update(Input(0.002, 0.8f, 0.0f));
  EXPECT_TRUE(out.co_contraction);
  EXPECT_FLOAT_EQ(out.velocity_rad_s, 0.0f);
  out = law.Update(Input(0.003, 0.0f, 0.0f));  // both relaxed: latch released
  EXPECT_FALSE(out.co_contraction);
  EXPECT_GT(law.Update(Input(0.004, 0.8f, 0.0f)).velocity_rad_s, 0.0f);
}

TEST(TwoChannel, WithoutLatchTheRemainingChannelMovesAtOnce) {
  VelocityLawConfig config = TwoChannel();
  config.two_channel.latch_co_contraction = false;
  VelocityLaw law(config);
  EXPECT_FLOAT_EQ(law.Update(Input(0.000, 0.8f, 0.7f)).velocity_rad_s, 0.0f);
  EXPECT_LT(law.Update(Input(0.001, 0.0f, 0.7f)).velocity_rad_s, 0.0f);
}

TEST(TwoChannel, NaNOnEitherChannelStops) {
  VelocityLaw law(TwoChannel());
  EXPECT_GT(law.Update(Input(0.0, 0.9f, 0.0f)).velocity_rad_s, 0.0f);
  VelocityOutput out = law.Update(Input(0.001, 0.9f, kNaN));
  EXPECT_FLOAT_EQ(out.velocity_rad_s, 0.0f);
  EXPECT_FALSE(out.input_valid);
  out = law.Update(Input(0.002, kNaN, 0.0f));
  EXPECT_FLOAT_EQ(out.velocity_rad_s, 0.0f);
  EXPECT_FALSE(out.input_valid);
}

// Feeds a constant activation from `start_s` for `duration_s` (1 kHz), then one sample at 0.
// Returns the output of the releasing sample; `peak_rad_s` gets the velocity of largest
// magnitude seen, with its sign.
VelocityOutput Contraction(VelocityLaw& law, double start_s, double duration_s, float activation,
                           float* peak_rad_s = nullptr, double rotation_deg = 300.0) {
  const int samples = static_cast<int>(std::lround(duration_s / kDt_s));
  float peak = 0.0f;
  for (int i = 0; i < samples; ++i) {
    const VelocityOutput out =
        law.Update(Input(start_s + i * kDt_s, activation, 0.0f, rotation_deg));
    if (std::fabs(out.velocity_rad_s) > std::fabs(peak)) peak = out.velocity_rad_s;
  }
  if (peak_rad_s != nullptr) *peak_rad_s = peak;
  return law.Update(Input(start_s + samples * kDt_s, 0.0f, 0.0f, rotation_deg));
}

TEST(OneChannel, SustainedContractionMovesAfterTheFlickWindow) {
  VelocityLaw law;  // one channel, flicks shorter than 0.3 s switch
  VelocityOutput out = law.Update(Input(10.0, 0.8f));
  EXPECT_TRUE(out.intention);
  EXPECT_EQ(out.direction, Direction::kNone);  // could still be a flick
  EXPECT_FLOAT_EQ(out.velocity_rad_s, 0.0f);
  EXPECT_FLOAT_EQ(law.Update(Input(10.299, 0.8f)).velocity_rad_s, 0.0f);
  out = law.Update(Input(10.300, 0.8f));
  EXPECT_EQ(out.direction, Direction::kCoil);
  EXPECT_FLOAT_EQ(out.velocity_rad_s, ProportionalSpeed(0.8f, 0.3f, kVmax));
  out = law.Update(Input(12.0, 0.475f));  // still proportional while held
  EXPECT_FLOAT_EQ(out.velocity_rad_s, kVmax / 4.0f);
  out = law.Update(Input(12.001, 0.0f));
  EXPECT_FLOAT_EQ(out.velocity_rad_s, 0.0f);
  EXPECT_FALSE(out.direction_switched);  // a long contraction does not switch
  EXPECT_EQ(out.selected_direction, Direction::kCoil);
}

TEST(OneChannel, FlickSwitchesDirectionWithoutMoving) {
  VelocityLaw law;
  EXPECT_EQ(law.Update(Input(0.0, 0.0f)).selected_direction, Direction::kCoil);
  float peak = -1.0f;
  VelocityOutput out = Contraction(law, 1.0, 0.15, 0.9f, &peak);
  EXPECT_FLOAT_EQ(peak, 0.0f);
  EXPECT_TRUE(out.direction_switched);
  EXPECT_EQ(out.selected_direction, Direction::kUncoil);
  // The next sustained contraction uncoils, at full speed for activation 1.
  out = Contraction(law, 2.0, 0.8, 1.0f, &peak);
  EXPECT_FLOAT_EQ(peak, -kVmax);
  EXPECT_FALSE(out.direction_switched);
  // Another flick switches back to coiling.
  out = Contraction(law, 4.0, 0.2, 0.6f, &peak);
  EXPECT_TRUE(out.direction_switched);
  EXPECT_EQ(out.selected_direction, Direction::kCoil);
  Contraction(law, 5.0, 1.0, 1.0f, &peak);
  EXPECT_FLOAT_EQ(peak, kVmax);
}

TEST(OneChannel, BlipsShorterThanTheMinimumAreIgnored) {
  VelocityLaw law;
  float peak = -1.0f;
  const VelocityOutput out = Contraction(law, 0.0, 0.02, 1.0f, &peak);
  EXPECT_FALSE(out.direction_switched);
  EXPECT_EQ(out.selected_direction, Direction::kCoil);
  EXPECT_FLOAT_EQ(peak, 0.0f);
}

TEST(OneChannel, FlickDitheringInsideTheHysteresisBandIsOneFlick) {
  VelocityLaw law;
  // 0.15 s of activation dithering between 0.27 and 0.33 after crossing 0.3: one flick.
  int switches = 0;
  for (int i = 0; i < 150; ++i) {
    const float activation = i == 0 ? 0.31f : (i % 2 == 0 ? 0.33f : 0.27f);
    switches += law.Update(Input(i * kDt_s, activation)).direction_switched ? 1 : 0;
  }
  switches += law.Update(Input(0.15, 0.0f)).direction_switched ? 1 : 0;
  EXPECT_EQ(switches, 1);
}

TEST(OneChannel, NaNDuringAFlickDoesNotSwitch) {
  VelocityLaw law;
  for (int i = 0; i < 100; ++i) law.Update(Input(i * kDt_s, 0.9f));
  VelocityOutput out = law.Update(Input(0.1, kNaN));
  EXPECT_FALSE(out.input_valid);
  EXPECT_FALSE(out.direction_switched);
  EXPECT_FLOAT_EQ(out.velocity_rad_s, 0.0f);
  out = law.Update(Input(0.101, 0.0f));
  EXPECT_FALSE(out.direction_switched);
  EXPECT_EQ(out.selected_direction, Direction::kCoil);
  // NaN while moving stops at once.
  for (int i = 0; i < 500; ++i) out = law.Update(Input(1.0 + i * kDt_s, 0.9f));
  EXPECT_GT(out.velocity_rad_s, 0.0f);
  EXPECT_FLOAT_EQ(law.Update(Input(1.5, kNaN)).velocity_rad_s, 0.0f);
}

TEST(OneChannel, ZeroFlickWindowMovesAtOnceAndNeverSwitches) {
  VelocityLawConfig config;
  config.one_channel.toggle_burst_max_s = 0.0;
  VelocityLaw law(config);
  EXPECT_GT(law.Update(Input(0.0, 0.9f)).velocity_rad_s, 0.0f);
  const VelocityOutput out = law.Update(Input(0.1, 0.0f));
  EXPECT_FALSE(out.direction_switched);
  EXPECT_EQ(out.selected_direction, Direction::kCoil);
}

TEST(OneChannel, EndsSelectTheFeasibleDirectionBetweenContractions) {
  VelocityLaw law;
  // Held at maximum coiling: it stays a (stopped) coil while the contraction lasts ...
  VelocityOutput out = Contraction(law, 0.0, 1.0, 1.0f, nullptr, 600.0);
  EXPECT_EQ(out.selected_direction, Direction::kUncoil);  // ... and reverses once released.
  EXPECT_TRUE(out.direction_switched);
  float peak = 0.0f;
  Contraction(law, 2.0, 1.0, 1.0f, &peak, 600.0);
  EXPECT_FLOAT_EQ(peak, -kVmax);  // uncoils from the end without a flick
  // At full extension the selection returns to coiling.
  out = law.Update(Input(4.0, 0.0f, 0.0f, 0.5));
  EXPECT_TRUE(out.direction_switched);
  EXPECT_EQ(out.selected_direction, Direction::kCoil);
  // Not while a contraction is held.
  VelocityLaw holding;
  for (int i = 0; i < 500; ++i) {
    out = holding.Update(Input(i * kDt_s, 1.0f, 0.0f, 600.0));
    EXPECT_FALSE(out.direction_switched) << i;
    EXPECT_EQ(out.selected_direction, Direction::kCoil);
    EXPECT_FLOAT_EQ(out.velocity_rad_s, 0.0f);
  }
}

TEST(OneChannel, WithoutReversalTheEndNeedsAFlick) {
  VelocityLawConfig config;
  config.one_channel.reverse_at_limits = false;
  VelocityLaw law(config);
  const VelocityOutput out = law.Update(Input(0.0, 0.0f, 0.0f, 600.0));
  EXPECT_FALSE(out.direction_switched);
  EXPECT_EQ(out.selected_direction, Direction::kCoil);
}

TEST(TravelLimits, StopsAtMaximumCoilingAndAtFullExtension) {
  const TravelLimitsConfig limits;
  bool limited = false;
  EXPECT_FLOAT_EQ(LimitVelocity(kVmax, 600.0, kVmax, limits, &limited), 0.0f);
  EXPECT_TRUE(limited);
  EXPECT_FLOAT_EQ(LimitVelocity(kVmax, 601.0, kVmax, limits), 0.0f);
  EXPECT_FLOAT_EQ(LimitVelocity(-kVmax, 600.0, kVmax, limits, &limited), -kVmax);  // away: free
  EXPECT_FALSE(limited);
  EXPECT_FLOAT_EQ(LimitVelocity(-kVmax, 0.0, kVmax, limits, &limited), 0.0f);
  EXPECT_TRUE(limited);
  EXPECT_FLOAT_EQ(LimitVelocity(-kVmax, -1.0, kVmax, limits), 0.0f);
  EXPECT_FLOAT_EQ(LimitVelocity(kVmax, 0.0, kVmax, limits), kVmax);
  EXPECT_FLOAT_EQ(LimitVelocity(kVmax, -1.0, kVmax, limits), kVmax);  // back into range
  EXPECT_FLOAT_EQ(LimitVelocity(kVmax, std::nan(""), kVmax, limits, &limited), 0.0f);
  EXPECT_TRUE(limited);
}

TEST(TravelLimits, SlowsLinearlyWithinTheMarginOfEachEnd) {
  const TravelLimitsConfig limits;  // margin 60 degrees, creep 0.1
  EXPECT_FLOAT_EQ(LimitVelocity(kVmax, 540.0, kVmax, limits), kVmax);
  EXPECT_FLOAT_EQ(LimitVelocity(kVmax, 555.0, kVmax, limits), 0.75f * kVmax);
  EXPECT_FLOAT_EQ(LimitVelocity(kVmax, 570.0, kVmax, limits), 0.5f * kVmax);
  EXPECT_FLOAT_EQ(LimitVelocity(kVmax, 594.0, kVmax, limits), 0.1f * kVmax);
  EXPECT_FLOAT_EQ(LimitVelocity(kVmax, 599.9, kVmax, limits), 0.1f * kVmax);  // creep
  EXPECT_FLOAT_EQ(LimitVelocity(-kVmax, 30.0, kVmax, limits), -0.5f * kVmax);
  EXPECT_FLOAT_EQ(LimitVelocity(-kVmax, 3.0, kVmax, limits), -0.1f * kVmax);
  // A slow request under the cap is left alone.
  bool limited = true;
  EXPECT_FLOAT_EQ(LimitVelocity(0.2f * kVmax, 570.0, kVmax, limits, &limited), 0.2f * kVmax);
  EXPECT_FALSE(limited);
  // Margin 0: full speed up to the end.
  TravelLimitsConfig abrupt;
  abrupt.slow_margin_deg = 0.0;
  EXPECT_FLOAT_EQ(LimitVelocity(kVmax, 599.9, kVmax, abrupt), kVmax);
}

// Closed loop: a full activation integrated at 1 kHz reaches each end, slows, and never passes.
TEST(TravelLimits, ClosedLoopReachesEachEndWithoutOvershoot) {
  // One control period at creep speed (0.1 of the maximum), degrees: the most it can overshoot.
  const double kCreepStep_deg = 0.1 * static_cast<double>(kVmax) * kDt_s * 180.0 / M_PI;
  VelocityLaw law(TwoChannel());
  double rotation_deg = 0.0;
  double max_rotation_deg = 0.0;
  float last_speed = kVmax;
  bool monotonic_slowing = true;
  for (int i = 0; i < 10'000; ++i) {
    const VelocityOutput out = law.Update(Input(i * kDt_s, 1.0f, 0.0f, rotation_deg));
    if (rotation_deg > 540.0 && out.velocity_rad_s > last_speed + 1e-6f) monotonic_slowing = false;
    last_speed = out.velocity_rad_s;
    rotation_deg += static_cast<double>(out.velocity_rad_s) * kDt_s * 180.0 / M_PI;
    max_rotation_deg = std::max(max_rotation_deg, rotation_deg);
  }
  EXPECT_TRUE(monotonic_slowing);
  EXPECT_GE(rotation_deg, 599.9);
  EXPECT_LE(max_rotation_deg, 600.0 + kCreepStep_deg + 1e-9);
  EXPECT_FLOAT_EQ(last_speed, 0.0f);

  double min_rotation_deg = rotation_deg;
  for (int i = 0; i < 10'000; ++i) {
    const VelocityOutput out = law.Update(Input(20.0 + i * kDt_s, 0.0f, 1.0f, rotation_deg));
    rotation_deg += static_cast<double>(out.velocity_rad_s) * kDt_s * 180.0 / M_PI;
    min_rotation_deg = std::min(min_rotation_deg, rotation_deg);
  }
  EXPECT_LE(rotation_deg, 0.1);
  EXPECT_GE(min_rotation_deg, -kCreepStep_deg - 1e-9);
}

TEST(VelocityLaw, LimitsApplyAfterTheDirectionLogic) {
  VelocityLaw law(TwoChannel());
  VelocityOutput out = law.Update(Input(0.0, 1.0f, 0.0f, 600.0));
  EXPECT_EQ(out.direction, Direction::kCoil);  // still asked for ...
  EXPECT_FLOAT_EQ(out.velocity_rad_s, 0.0f);   // ... but stopped
  EXPECT_TRUE(out.speed_limited);
  out = law.Update(Input(0.001, 1.0f, 0.0f, std::nan("")));
  EXPECT_FLOAT_EQ(out.velocity_rad_s, 0.0f);
  EXPECT_FALSE(out.input_valid);
}

TEST(VelocityLaw, BadConfigNamesTheField) {
  const auto with = [](const std::function<void(VelocityLawConfig&)>& change) {
    return [change] {
      VelocityLawConfig config;
      change(config);
      VelocityLaw law(config);
    };
  };
  ExpectInvalid(with([](VelocityLawConfig& c) { c.max_velocity_rad_s = 0.0f; }),
                "max_velocity_rad_s");
  ExpectInvalid(with([](VelocityLawConfig& c) { c.max_velocity_rad_s = kNaN; }),
                "max_velocity_rad_s");
  ExpectInvalid(with([](VelocityLawConfig& c) { c.intention.threshold = 1.2f; }),
                "intention.threshold");
  ExpectInvalid(with([](VelocityLawConfig& c) { c.intention.hysteresis = 0.35f; }),
                "intention.hysteresis");
  ExpectInvalid(with([](VelocityLawConfig& c) { c.one_channel.toggle_burst_max_s = -1.0; }),
                "one_channel.toggle_burst_max_s");
  ExpectInvalid(with([](VelocityLawConfig& c) { c.one_channel.toggle_burst_min_s = 0.3; }),
                "one_channel.toggle_burst_min_s");
  ExpectInvalid(with([](VelocityLawConfig& c) { c.one_channel.toggle_burst_min_s = kNaN; }),
                "one_channel.toggle_burst_min_s");
  ExpectInvalid(with([](VelocityLawConfig& c) { c.limits.max_coil_rotation_deg = -5.0; }),
                "limits.max_coil_rotation_deg");
  ExpectInvalid(with([](VelocityLawConfig& c) { c.limits.extended_rotation_deg = kNaN; }),
                "limits.extended_rotation_deg");
  ExpectInvalid(with([](VelocityLawConfig& c) { c.limits.slow_margin_deg = -1.0; }),
                "limits.slow_margin_deg");
  ExpectInvalid(with([](VelocityLawConfig& c) { c.limits.slow_margin_deg = 400.0; }),
                "limits.slow_margin_deg");
  ExpectInvalid(with([](VelocityLawConfig& c) { c.limits.creep_speed_fraction = 0.0; }),
                "limits.creep_speed_fraction");
  ExpectInvalid(with([](VelocityLawConfig& c) { c.limits.at_limit_tolerance_deg = kNaN; }),
                "limits.at_limit_tolerance_deg");
}

TEST(VelocityLaw, ResetForgetsTheSelectedDirection) {
  VelocityLaw law;
  EXPECT_TRUE(Contraction(law, 0.0, 0.1, 0.9f).direction_switched);
  law.Reset();
  EXPECT_EQ(law.Update(Input(1.0, 0.0f)).selected_direction, Direction::kCoil);
  EXPECT_STREQ(DirectionName(Direction::kUncoil), "uncoil");
}

TEST(VelocityLawSettings, OverridesOnlyTheFieldsSet) {
  tentacle::config::VelocityLawSettings settings;
  tentacle::config::ParseText(
      "mode: TWO_CHANNEL\nmax_velocity_rad_s: 4\nintention { threshold: 0.25 }\n"
      "limits { max_coil_rotation_deg: 500 slow_margin_deg: 40 }\n",
      "inline", settings);
  const VelocityLawConfig config = VelocityLawConfigFromSettings(settings);
  EXPECT_EQ(config.mode, ChannelMode::kTwoChannel);
  EXPECT_FLOAT_EQ(config.max_velocity_rad_s, 4.0f);
  EXPECT_FLOAT_EQ(config.intention.threshold, 0.25f);
  EXPECT_FLOAT_EQ(config.intention.hysteresis, 0.05f);  // default kept
  EXPECT_DOUBLE_EQ(config.limits.max_coil_rotation_deg, 500.0);
  EXPECT_DOUBLE_EQ(config.limits.slow_margin_deg, 40.0);
  EXPECT_DOUBLE_EQ(config.limits.creep_speed_fraction, 0.1);
  EXPECT_DOUBLE_EQ(config.one_channel.toggle_burst_max_s, 0.3);
  // An empty file is the defaults.
  settings.Clear();
  EXPECT_EQ(VelocityLawConfigFromSettings(settings).mode, ChannelMode::kOneChannel);
}

TEST(VelocityLawSettings, InvalidValuesAndFilesAreNamed) {
  tentacle::config::VelocityLawSettings settings;
  settings.mutable_intention()->set_hysteresis(0.5);
  try {
    VelocityLawConfigFromSettings(settings);
    ADD_FAILURE();
  } catch (const tentacle::config::ConfigError& error) {
    EXPECT_NE(std::string(error.what()).find("intention.hysteresis"), std::string::npos)
        << error.what();
  }
  const std::string path = ::testing::TempDir() + "/tentacle_control_velocity_law.txtpb";
  std::ofstream(path) << "one_channel {\n  toggle_burst_min_s: 0.5\n}\n";
  try {
    LoadVelocityLawConfig(path);
    ADD_FAILURE();
  } catch (const tentacle::config::ConfigError& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("one_channel.toggle_burst_min_s"), std::string::npos) << what;
  }
  std::ofstream(path) << "limits { max_coil_deg: 5 }\n";  // unknown field
  EXPECT_THROW(LoadVelocityLawConfig(path), tentacle::config::ConfigError);
  std::ofstream(path) << "limits { max_coil_rotation_deg: 720 }\n";
  EXPECT_DOUBLE_EQ(LoadVelocityLawConfig(path).limits.max_coil_rotation_deg, 720.0);
}

}  // namespace
}  // namespace tentacle::control
