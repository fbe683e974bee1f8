// Unit tests of the detector's text-format settings: an empty block is the struct's defaults,
// every field overrides its member, errors name the field (and the file), and the rig's shipped
// file adds nothing to the defaults, so the service and tentacle-detect agree on it.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "tentacle/config/text_config.h"
#include "tentacle/detection/contact_detector_settings.h"

namespace tentacle::detection {
namespace {

using tentacle::config::ConfigError;
using tentacle::config::ContactDetectorSettings;
using tentacle::config::DetectionServiceConfig;

void ExpectSameConfig(const ContactDetectorConfig& a, const ContactDetectorConfig& b) {
  EXPECT_EQ(a.sample_rate_hz, b.sample_rate_hz);
  EXPECT_EQ(a.median_samples, b.median_samples);
  EXPECT_EQ(a.cutoff_hz, b.cutoff_hz);
  EXPECT_EQ(a.settle_s, b.settle_s);
  EXPECT_EQ(a.baseline_s, b.baseline_s);
  EXPECT_EQ(a.k, b.k);
  EXPECT_EQ(a.consecutive, b.consecutive);
  EXPECT_EQ(a.robust, b.robust);
  EXPECT_EQ(a.motion_threshold_rad_s, b.motion_threshold_rad_s);
  EXPECT_EQ(a.min_sigma_ma_s, b.min_sigma_ma_s);
  EXPECT_EQ(a.directional, b.directional);
  EXPECT_EQ(a.motion_compensation, b.motion_compensation);
  EXPECT_EQ(a.max_gap_s, b.max_gap_s);
}

TEST(ContactDetectorSettings, AnEmptyBlockKeepsTheBase) {
  ExpectSameConfig(ContactDetectorConfigFromSettings(ContactDetectorSettings{}),
                   ContactDetectorConfig{});
  ExpectSameConfig(ContactDetectorConfigFromSettings(ContactDetectorSettings{}, PaperRule()),
                   PaperRule());
}

TEST(ContactDetectorSettings, EveryFieldOverridesItsMember) {
  DetectionServiceConfig file;
  tentacle::config::ParseText(
      "detector { sample_rate_hz: 500 median_samples: 5 cutoff_hz: 12 settle_s: 0.3 "
      "baseline_s: 0.45 k: 5 consecutive: 7 robust: true motion_threshold_rad_s: 0.1 "
      "min_sigma_ma_s: 20 motion_compensation: false max_gap_s: 0.1 }",
      "detection.txtpb", file);
  const ContactDetectorConfig c = ContactDetectorConfigFromSettings(file.detector());
  EXPECT_EQ(c.sample_rate_hz, 500.0);
  EXPECT_EQ(c.median_samples, 5);
  EXPECT_EQ(c.cutoff_hz, 12.0);
  EXPECT_EQ(c.settle_s, 0.3);
  EXPECT_EQ(c.baseline_s, 0.45);
  EXPECT_EQ(c.k, 5.0);
  EXPECT_EQ(c.consecutive, 7);
  EXPECT_TRUE(c.robust);
  EXPECT_EQ(c.motion_threshold_rad_s, 0.1);
  EXPECT_EQ(c.min_sigma_ma_s, 20.0);
  EXPECT_FALSE(c.motion_compensation);
  EXPECT_EQ(c.max_gap_s, 0.1);
}

TEST(ContactDetectorSettings, AnInvalidResultNamesTheField) {
  ContactDetectorSettings settings;
  settings.set_cutoff_hz(600.0);  // above Nyquist of the default 1 kHz grid
  try {
    ContactDetectorConfigFromSettings(settings);
    FAIL() << "accepted a cutoff above Nyquist";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("detector.cutoff_hz: 600 ", 0), 0u) << e.what();
  }
  settings.Clear();
  settings.set_max_gap_s(0.0);
  try {
    ContactDetectorConfigFromSettings(settings);
    FAIL() << "accepted max_gap_s 0";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("detector.max_gap_s: 0 ", 0), 0u) << e.what();
  }
}

TEST(ContactDetectorSettings, LoadingAFileNamesItInErrors) {
  const std::string path = ::testing::TempDir() + "detection_settings_test.txtpb";
  {
    std::ofstream out(path);
    out << "motor_ids: 1\ndetector { k: 0 }\n";
  }
  try {
    LoadContactDetectorConfig(path);
    FAIL() << "accepted k 0";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": detector.k: 0 ", 0), 0u) << e.what();
  }
  {
    std::ofstream out(path);
    out << "detector { k: 5 }\n";
  }
  EXPECT_EQ(LoadContactDetectorConfig(path).k, 5.0);
  EXPECT_EQ(LoadContactDetectorConfig(path, PaperRule()).cutoff_hz, 15.0) << "the base shows";
  std::remove(path.c_str());
  EXPECT_THROW(LoadContactDetectorConfig(path), ConfigError);  // missing file
}

TEST(ContactDetectorSettings, TheRigsFileIsTheDefaults) {
  // One source of defaults: the shipped file must not restate or contradict the header, so
  // the service with it, the service without a config and tentacle-detect without flags agree.
  const std::string path = std::string(TENTACLE_SOURCE_DIR) + "/deploy/sim-rig/detection.txtpb";
  ExpectSameConfig(LoadContactDetectorConfig(path), ContactDetectorConfig{});
  DetectionServiceConfig file;
  tentacle::config::LoadTextFile(path, file);
  EXPECT_EQ(file.detector().ByteSizeLong(), 0u)
      << "set in the file: " << file.detector().ShortDebugString();
  ASSERT_EQ(file.motor_ids_size(), 1);
  EXPECT_EQ(file.motor_ids(0), 1u);
}

}  // namespace
}  // namespace tentacle::detection
