// Unit tests of the haptic zones: borders, cumulative tactors, hysteresis on a dithering
// rotation, onset pulse timing and the settings schema.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <random>
#include <string>

#include "tentacle/config/text_config.h"
#include "tentacle/haptics/zones.h"
#include "tentacle/haptics/zones_settings.h"

namespace tentacle::haptics {
namespace {

constexpr float kSteady = 0.6f;
constexpr float kOnset = 1.0f;

ZonesConfig NoOnset() {
  ZonesConfig config;
  config.onset_enabled = false;
  return config;
}

TEST(Zones, BordersAtEvery200Degrees) {
  const ZonesConfig config;
  const double rotations[] = {0.0, 199.0, 201.0, 401.0, 599.0, 601.0};
  const int expected[] = {0, 1, 2, 3, 3, 3};
  Zones sweeping(config);
  for (int i = 0; i < 6; ++i) {
    EXPECT_EQ(ZoneOf(rotations[i], config), expected[i]) << rotations[i];
    EXPECT_EQ(Zones(config).Update(0.0, rotations[i]).zone, expected[i]) << rotations[i];
    EXPECT_EQ(sweeping.Update(i, rotations[i]).zone, expected[i]) << rotations[i];
  }
  EXPECT_EQ(ZoneOf(9.9, config), 0);  // inside the rest band
  EXPECT_EQ(ZoneOf(10.0, config), 1);
  EXPECT_EQ(ZoneOf(200.0, config), 2);  // entered exactly at the border
  EXPECT_EQ(ZoneOf(400.0, config), 3);
  EXPECT_EQ(ZoneOf(-3.0, config), 0);
  EXPECT_EQ(ZoneOf(std::nan(""), config), 0);
}

TEST(Zones, TactorsAreCumulative) {
  Zones zones(NoOnset());
  ZoneOutput out = zones.Update(0.0, 0.0);
  EXPECT_EQ(out.tactor_count, 3u);
  for (float intensity : out.intensity) EXPECT_FLOAT_EQ(intensity, 0.0f);
  out = zones.Update(0.1, 100.0);
  EXPECT_FLOAT_EQ(out.intensity[0], kSteady);
  EXPECT_FLOAT_EQ(out.intensity[1], 0.0f);
  EXPECT_FLOAT_EQ(out.intensity[2], 0.0f);
  out = zones.Update(0.2, 300.0);  // zone 2: tactors 1 and 2
  EXPECT_EQ(out.zone, 2);
  EXPECT_FLOAT_EQ(out.intensity[0], kSteady);
  EXPECT_FLOAT_EQ(out.intensity[1], kSteady);
  EXPECT_FLOAT_EQ(out.intensity[2], 0.0f);
  out = zones.Update(0.3, 500.0);
  for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(out.intensity[i], kSteady);
  for (std::size_t i = 3; i < kMaxTactors; ++i) EXPECT_FLOAT_EQ(out.intensity[i], 0.0f);
  out = zones.Update(0.4, 0.0);  // back at rest: all off
  EXPECT_EQ(out.zone, 0);
  for (float intensity : out.intensity) EXPECT_FLOAT_EQ(intensity, 0.0f);
}

TEST(Zones, ZoneIsLeftOnlyAHysteresisBelowItsBorder) {
  Zones zones(NoOnset());
  EXPECT_EQ(zones.Update(0.0, 201.0).zone, 2);
  EXPECT_EQ(zones.Update(0.1, 199.0).zone, 2);
  EXPECT_EQ(zones.Update(0.2, 195.0).zone, 2);
  EXPECT_EQ(zones.Update(0.3, 194.9).zone, 1);
  EXPECT_EQ(zones.Update(0.4, 199.9).zone, 1);  // entering needs the border itself
  EXPECT_EQ(zones.Update(0.5, 200.0).zone, 2);
  // Rest: zone 1 starts at 10 degrees and ends below 5.
  EXPECT_EQ(zones.Update(0.6, 6.0).zone, 1);
  EXPECT_EQ(zones.Update(0.7, 4.9).zone, 0);
  // A large drop leaves several zones at once.
  EXPECT_EQ(zones.Update(0.8, 590.0).zone, 3);
  EXPECT_EQ(zones.Update(0.9, 100.0).zone, 1);
}

// Zone changes while the rotation dithers +-3 degrees (seeded) around a border, coming from
// below; `hysteresis_deg` as configured.
int ZoneChangesOnDitheringBorder(double hysteresis_deg) {
  ZonesConfig config = NoOnset();
  config.hysteresis_deg = hysteresis_deg;
  Zones zones(config);
  std::mt19937 engine(99);
  std::uniform_real_distribution<double> dither(-3.0, 3.0);
  zones.Update(0.0, 150.0);
  int changes = 0;
  for (int i = 1; i <= 2000; ++i) {
    changes += zones.Update(i * 0.002, 200.0 + dither(engine)).zone_changed ? 1 : 0;
  }
  return changes;
}

TEST(Zones, DitheringOnABorderDoesNotChatter) {
  EXPECT_EQ(ZoneChangesOnDitheringBorder(5.0), 1);    // entered zone 2 once, then held
  EXPECT_GT(ZoneChangesOnDitheringBorder(0.0), 100);  // without hysteresis it would chatter
}

TEST(Zones, OnsetPulseMarksEachStartingTactor) {
  Zones zones;  // onset 1.0 for 0.2 s, steady 0.6
  ZoneOutput out = zones.Update(0.0, 0.0);
  EXPECT_FALSE(out.onset_active);
  out = zones.Update(1.0, 250.0);  // tactors 1 and 2 start together
  EXPECT_TRUE(out.zone_changed);
  EXPECT_TRUE(out.onset_active);
  EXPECT_FLOAT_EQ(out.intensity[0], kOnset);
  EXPECT_FLOAT_EQ(out.intensity[1], kOnset);
  out = zones.Update(1.199, 260.0);
  EXPECT_TRUE(out.onset_active);
  EXPECT_FALSE(out.zone_changed);
  out = zones.Update(1.2, 270.0);  // pulse over: steady
  EXPECT_FALSE(out.onset_active);
  EXPECT_FLOAT_EQ(out.intensity[0], kSteady);
  EXPECT_FLOAT_EQ(out.intensity[1], kSteady);
  // Tactor 3 starts: only it pulses.
  out = zones.Update(2.0, 410.0);
  EXPECT_TRUE(out.onset_active);
  EXPECT_FLOAT_EQ(out.intensity[0], kSteady);
  EXPECT_FLOAT_EQ(out.intensity[1], kSteady);
  EXPECT_FLOAT_EQ(out.intensity[2], kOnset);
  out = zones.Update(2.25, 420.0);
  EXPECT_FALSE(out.onset_active);
  EXPECT_FLOAT_EQ(out.intensity[2], kSteady);
  // Leaving and re-entering zone 3 pulses again.
  EXPECT_EQ(zones.Update(3.0, 300.0).zone, 2);
  out = zones.Update(3.5, 400.0);
  EXPECT_TRUE(out.onset_active);
  EXPECT_FLOAT_EQ(out.intensity[2], kOnset);
  EXPECT_FALSE(zones.Update(3.7, 400.0).onset_active);
}

TEST(Zones, OnsetCanBeDisabledOrZeroLength) {
  Zones disabled(NoOnset());
  ZoneOutput out = disabled.Update(0.0, 100.0);
  EXPECT_FALSE(out.onset_active);
  EXPECT_FLOAT_EQ(out.intensity[0], kSteady);
  ZonesConfig zero;
  zero.onset_duration_s = 0.0;
  Zones instant(zero);
  out = instant.Update(0.0, 100.0);
  EXPECT_FALSE(out.onset_active);
  EXPECT_FLOAT_EQ(out.intensity[0], kSteady);
}

TEST(Zones, NaNRotationHoldsTheZoneAndResetClears) {
  Zones zones(NoOnset());
  EXPECT_EQ(zones.Update(0.0, 300.0).zone, 2);
  const ZoneOutput out = zones.Update(0.1, std::nan(""));
  EXPECT_EQ(out.zone, 2);
  EXPECT_FALSE(out.zone_changed);
  EXPECT_FLOAT_EQ(out.intensity[1], kSteady);
  zones.Reset();
  EXPECT_EQ(zones.zone(), 0);
}

TEST(Zones, OtherGeometries) {
  ZonesConfig config = NoOnset();
  config.tactor_count = 5;
  config.zone_width_deg = 100.0;
  Zones zones(config);
  EXPECT_EQ(zones.Update(0.0, 450.0).zone, 5);
  const ZoneOutput out = zones.Update(0.1, 1000.0);
  EXPECT_EQ(out.zone, 5);
  EXPECT_EQ(out.tactor_count, 5u);
  EXPECT_FLOAT_EQ(out.intensity[4], kSteady);
  EXPECT_FLOAT_EQ(out.intensity[5], 0.0f);
}

TEST(Zones, BadConfigNamesTheField) {
  const auto expect = [](const std::function<void(ZonesConfig&)>& change,
                         const std::string& field) {
    ZonesConfig config;
    change(config);
    try {
      Zones zones(config);
      ADD_FAILURE() << "accepted; expected an error naming " << field;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(field), std::string::npos) << error.what();
    }
  };
  EXPECT_TRUE(ZonesConfig{}.Validate().empty());
  expect([](ZonesConfig& c) { c.zone_width_deg = 0.0; }, "zone_width_deg");
  expect([](ZonesConfig& c) { c.zone_width_deg = std::nan(""); }, "zone_width_deg");
  expect([](ZonesConfig& c) { c.tactor_count = 0; }, "tactor_count");
  expect([](ZonesConfig& c) { c.tactor_count = 9; }, "tactor_count");
  expect([](ZonesConfig& c) { c.hysteresis_deg = -1.0; }, "hysteresis_deg");
  expect([](ZonesConfig& c) { c.hysteresis_deg = 100.0; }, "hysteresis_deg");
  expect([](ZonesConfig& c) { c.rest_band_deg = 5.0; }, "rest_band_deg");  // == hysteresis
  expect([](ZonesConfig& c) { c.rest_band_deg = 196.0; }, "rest_band_deg");
  expect([](ZonesConfig& c) { c.steady_intensity = 1.1f; }, "steady_intensity");
  expect([](ZonesConfig& c) { c.onset_intensity = -0.1f; }, "onset_intensity");
  expect([](ZonesConfig& c) { c.onset_intensity = std::nanf(""); }, "onset_intensity");
  expect([](ZonesConfig& c) { c.onset_duration_s = -0.1; }, "onset_duration_s");
}

TEST(ZonesSettings, OverridesOnlyTheFieldsSetAndNamesBadOnes) {
  tentacle::config::HapticZonesSettings settings;
  tentacle::config::ParseText("tactor_count: 4\nonset_duration_s: 0.3\n", "inline", settings);
  const ZonesConfig config = ZonesConfigFromSettings(settings);
  EXPECT_EQ(config.tactor_count, 4u);
  EXPECT_DOUBLE_EQ(config.onset_duration_s, 0.3);
  EXPECT_DOUBLE_EQ(config.zone_width_deg, 200.0);
  EXPECT_FLOAT_EQ(config.steady_intensity, kSteady);

  const std::string path = ::testing::TempDir() + "/tentacle_haptic_zones.txtpb";
  std::ofstream(path) << "hysteresis_deg: 150\n";
  try {
    LoadZonesConfig(path);
    ADD_FAILURE();
  } catch (const tentacle::config::ConfigError& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("hysteresis_deg"), std::string::npos) << what;
  }
  std::ofstream(path) << "zone_width_deg: 180\nrest_band_deg: 8\n";
  EXPECT_DOUBLE_EQ(LoadZonesConfig(path).zone_width_deg, 180.0);
}

}  // namespace
}  // namespace tentacle::haptics
