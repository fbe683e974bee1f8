// Strict text-format loading: good files load, bad ones fail naming the field and line.
#include <gtest/gtest.h>

#include <fstream>

#include "tentacle/config/calibration.pb.h"
#include "tentacle/config/detection_service.pb.h"
#include "tentacle/config/text_config.h"

namespace tentacle::config {
namespace {

TEST(TextConfig, ParsesWithDefaults) {
  CalibrationProfile profile;
  ParseText("user: \"ada\"\nrest_level: 5.5\nreference_level: 120\n", "inline", profile);
  EXPECT_EQ(profile.user(), "ada");
  EXPECT_DOUBLE_EQ(profile.rest_level(), 5.5);
  EXPECT_EQ(profile.method(), CalibrationProfile::MVC);
  EXPECT_DOUBLE_EQ(profile.reference_activation(), 1.0);
  EXPECT_DOUBLE_EQ(profile.sample_rate_hz(), 1000.0);
}

TEST(TextConfig, UnknownFieldIsNamedWithItsLine) {
  CalibrationProfile profile;
  try {
    ParseText("user: \"ada\"\nrest_levle: 5\n", "ada.txtpb", profile);
    FAIL();
  } catch (const ConfigError& error) {
    std::string what = error.what();
    EXPECT_NE(what.find("ada.txtpb:2:"), std::string::npos) << what;
    EXPECT_NE(what.find("rest_levle"), std::string::npos) << what;
  }
}

TEST(TextConfig, WrongTypeIsAnError) {
  CalibrationProfile profile;
  try {
    ParseText("rest_level: \"high\"\n", "x", profile);
    FAIL();
  } catch (const ConfigError& error) {
    EXPECT_NE(std::string(error.what()).find("rest_level"), std::string::npos) << error.what();
  }
  EXPECT_THROW(ParseText("method: SOMETIMES\n", "x", profile), ConfigError);
  EXPECT_THROW(ParseText("garbage {{{", "x", profile), ConfigError);
}

TEST(TextConfig, NanAndInfinityAreErrorsNamingTheField) {
  CalibrationProfile profile;
  for (const char* value : {"nan", "inf", "-inf", "-nan"}) {
    try {
      ParseText(std::string("user: \"ada\"\nrest_level: ") + value + "\n", "ada.txtpb", profile);
      ADD_FAILURE() << value << " was accepted";
    } catch (const ConfigError& error) {
      const std::string what = error.what();
      EXPECT_EQ(what.rfind("ada.txtpb: rest_level is ", 0), 0u) << what;
      EXPECT_NE(what.find("not a finite number"), std::string::npos) << what;
    }
  }
  DetectionServiceConfig detection;  // in a nested message, with its path
  try {
    ParseText("motor_ids: 1\ndetector { k: 4 cutoff_hz: nan }\n", "detection.txtpb", detection);
    ADD_FAILURE() << "a nested nan was accepted";
  } catch (const ConfigError& error) {
    EXPECT_NE(std::string(error.what()).find("detection.txtpb: detector.cutoff_hz is nan"),
              std::string::npos)
        << error.what();
  }
  EXPECT_NO_THROW(ParseText("detector { k: 4 cutoff_hz: 3 }\n", "detection.txtpb", detection));
}

TEST(TextConfig, SaveAndLoadRoundTrip) {
  const std::string path = ::testing::TempDir() + "/tentacle_cfg/profiles/ada.txtpb";
  CalibrationProfile out;
  out.set_user("ada");
  out.set_method(CalibrationProfile::RVC);
  out.set_reference_activation(0.5);
  out.set_reference_level(60);
  SaveTextFile(path, out);
  CalibrationProfile in;
  LoadTextFile(path, in);
  EXPECT_EQ(in.user(), "ada");
  EXPECT_EQ(in.method(), CalibrationProfile::RVC);
  EXPECT_DOUBLE_EQ(in.reference_activation(), 0.5);
  EXPECT_THROW(LoadTextFile(path + ".missing", in), ConfigError);
}

}  // namespace
}  // namespace tentacle::config
