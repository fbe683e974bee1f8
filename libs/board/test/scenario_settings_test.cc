// The scenario translator: defaults, phases, overrides, and errors that name file and field.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "tentacle/board/scenario_settings.h"
#include "tentacle/config/scenario.pb.h"
#include "tentacle/config/text_config.h"

namespace tentacle::board {
namespace {

// Per process: builds in other directories may run this test at the same time.
std::string Dir() {
  std::string base = ::testing::TempDir();
  if (!base.empty() && base.back() == '/') base.pop_back();
  return base + "/board_scenario." + std::to_string(::getpid());
}

std::string Write(const std::string& name, const std::string& text) {
  std::filesystem::create_directories(Dir());
  const std::string path = Dir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

std::string ErrorOf(const std::string& text, double rate = 0.0, int channels = 0) {
  try {
    LoadSynthSettings(Write("bad.txtpb", text), rate, channels);
  } catch (const config::ConfigError& error) {
    return error.what();
  }
  return "";
}

TEST(ScenarioSettings, DefaultsFollowTheSchema) {
  config::Scenario scenario;
  const SynthSettings s = SynthSettingsFromScenario(scenario);
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.channel_count, 1);
  EXPECT_EQ(s.sample_rate_hz, 1000.0);
  EXPECT_EQ(s.adc_bits, 10);
  EXPECT_EQ(s.dc_offset_counts, 512.0);
  EXPECT_EQ(s.mvc_amplitude_counts, 180.0);
  EXPECT_EQ(s.hum_frequency_hz, 60.0);
  EXPECT_EQ(s.band_low_hz, 20.0);
  EXPECT_EQ(s.band_high_hz, 450.0);
  EXPECT_TRUE(s.phases.empty());
  EXPECT_EQ(ValidateSynthSettings(s), "");
}

TEST(ScenarioSettings, PhasesAndOverrides) {
  const std::string path = Write("ok.txtpb", R"(
    name: "two channels" seed: 42
    emg { channel_count: 2 adc_bits: 12 dc_offset_counts: 2048 }
    phases { label: "rest" duration_s: 1 }
    phases { label: "ramp" duration_s: 2 start_activation: 0 end_activation: 0.8 }
    phases { label: "hold" duration_s: 0.5 start_activation: 0.8 }
    phases { label: "other" duration_s: 3 start_activation: 0.2 channel: 1 }
  )");
  SynthSettings s = LoadSynthSettings(path);
  EXPECT_EQ(s.seed, 42u);
  EXPECT_EQ(s.channel_count, 2);
  EXPECT_EQ(s.adc_bits, 12);
  ASSERT_EQ(s.phases.size(), 4u);
  EXPECT_EQ(s.phases[1].label, "ramp");
  EXPECT_DOUBLE_EQ(s.phases[1].end_activation, 0.8);
  EXPECT_DOUBLE_EQ(s.phases[2].end_activation, 0.8);  // a hold: end defaults to start
  EXPECT_EQ(s.phases[3].channel, 1);
  EXPECT_DOUBLE_EQ(SessionDuration(s.phases), 3.5);
  s = LoadSynthSettings(path, 2000.0, 3);
  EXPECT_EQ(s.sample_rate_hz, 2000.0);
  EXPECT_EQ(s.channel_count, 3);
}

TEST(ScenarioSettings, ErrorsNameFileAndField) {
  const std::string file = Dir() + "/bad.txtpb";
  EXPECT_EQ(ErrorOf("emg { channel_count: 17 }"),
            file + ": emg.channel_count: 17 is outside 1..16");
  EXPECT_EQ(ErrorOf("phases { duration_s: 1 channel: 1 }"),
            file + ": phases[0].channel: 1 but the board has 1 channel(s)");
  EXPECT_EQ(ErrorOf("phases { duration_s: 1 channel: 1 }", 0.0, 2), "");
  EXPECT_EQ(ErrorOf("phases { duration_s: 1 } phases { label: \"x\" start_activation: 1 }"),
            file + ": phases[1] ('x'): duration_s is missing");
  EXPECT_EQ(ErrorOf("phases { duration_s: 1 end_activation: 1.5 }"),
            file + ": phases[0].end_activation: 1.5 is outside [0, 1]");
  EXPECT_EQ(ErrorOf("phases { duration_s: -2 }"), file + ": phases[0].duration_s: -2 must be > 0");
  EXPECT_EQ(ErrorOf("", 500.0),
            file +
                ": emg.band_high_hz: 450 Hz must lie between 0 and half the sample rate "
                "(250 Hz)");
  EXPECT_EQ(ErrorOf("emg { band_low_hz: 300 band_high_hz: 200 }"),
            file + ": emg.band_low_hz: 300 must be below emg.band_high_hz (200)");
  EXPECT_EQ(ErrorOf("emg { adc_bits: 10 dc_offset_counts: 2048 }"),
            file + ": emg.dc_offset_counts: 2048 is outside the ADC range 0..1023");
  EXPECT_EQ(ErrorOf("emg { rest_noise_counts: -1 }"),
            file + ": emg.rest_noise_counts: -1 must be finite and >= 0");
  // Unknown fields are the strict loader's (text_config.h) and name the line.
  const std::string unknown = ErrorOf("emg { bogus: 1 }");
  EXPECT_NE(unknown.find("bogus"), std::string::npos) << unknown;
}

}  // namespace
}  // namespace tentacle::board
