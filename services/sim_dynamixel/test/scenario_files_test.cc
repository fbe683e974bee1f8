// Every scenario in deploy/scenarios/ loads with the strict text loader and makes sense: phases
// with positive durations and activations in [0, 1] on existing channels, the calibration rest
// and MVC first, and object and motor sections the plant can use.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "scenario_plant.h"
#include "tentacle/config/scenario.pb.h"
#include "tentacle/config/text_config.h"

namespace tentacle::sim_dynamixel {
namespace {

std::vector<std::filesystem::path> ScenarioFiles() {
  std::vector<std::filesystem::path> files;
  const std::filesystem::path dir =
      std::filesystem::path(TENTACLE_SOURCE_DIR) / "deploy" / "scenarios";
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == ".txtpb") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

bool InUnitRange(double v) { return std::isfinite(v) && v >= 0.0 && v <= 1.0; }

TEST(ScenarioFiles, TheFourScenariosExist) {
  std::vector<std::string> names;
  for (const auto& file : ScenarioFiles()) names.push_back(file.filename().string());
  for (const char* name :
       {"free_coil.txtpb", "grasp_200g.txtpb", "grasp_90g.txtpb", "noisy_user.txtpb"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name;
  }
}

TEST(ScenarioFiles, EveryFileLoadsStrictlyAndIsValid) {
  const auto files = ScenarioFiles();
  ASSERT_FALSE(files.empty());
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    config::Scenario scenario;
    ASSERT_NO_THROW(config::LoadTextFile(file.string(), scenario));
    EXPECT_EQ(scenario.name() + ".txtpb", file.filename().string());
    EXPECT_FALSE(scenario.description().empty());
    ASSERT_GE(scenario.phases_size(), 4);
    const std::uint32_t channels = scenario.emg().channel_count();
    EXPECT_GE(channels, 1u);
    EXPECT_LE(channels, 16u);
    for (const auto& phase : scenario.phases()) {
      SCOPED_TRACE(phase.label());
      EXPECT_FALSE(phase.label().empty());
      EXPECT_TRUE(std::isfinite(phase.duration_s()) && phase.duration_s() > 0.0);
      EXPECT_TRUE(InUnitRange(phase.start_activation()));
      const double end =
          phase.has_end_activation() ? phase.end_activation() : phase.start_activation();
      EXPECT_TRUE(InUnitRange(end));
      EXPECT_LT(phase.channel(), channels);
    }
    // A session calibrates first: rest, then MVC, with the durations the header gives. A trial
    // without calibration (both durations 0: the session loads stored profiles) starts at once.
    const bool calibrates =
        scenario.calibration_rest_s() > 0.0 || scenario.calibration_mvc_s() > 0.0;
    if (calibrates) {
      EXPECT_GT(scenario.calibration_rest_s(), 0.0);
      EXPECT_GT(scenario.calibration_mvc_s(), 0.0);
      EXPECT_EQ(scenario.phases(0).label(), "rest");
      EXPECT_DOUBLE_EQ(scenario.phases(0).duration_s(), scenario.calibration_rest_s());
      EXPECT_EQ(scenario.phases(1).label(), "mvc");
      EXPECT_DOUBLE_EQ(scenario.phases(1).duration_s(), scenario.calibration_mvc_s());
    } else {
      for (const auto& phase : scenario.phases()) EXPECT_NE(phase.label(), "mvc");
    }
    // Then the trial: something coils, and a whole session also uncoils.
    bool coils = false, uncoils = false;
    for (const auto& phase : scenario.phases()) {
      coils |= phase.label() == "coil";
      uncoils |= phase.label() == "uncoil";
    }
    EXPECT_TRUE(coils);
    if (calibrates) {
      EXPECT_TRUE(uncoils);
    }
    EXPECT_EQ(ValidateForPlant(scenario), "");
  }
}

TEST(ScenarioFiles, GraspScenariosCarryTheirObject) {
  config::Scenario scenario;
  config::LoadTextFile(std::string(TENTACLE_SOURCE_DIR) + "/deploy/scenarios/grasp_200g.txtpb",
                       scenario);
  EXPECT_TRUE(scenario.object().present());
  EXPECT_DOUBLE_EQ(scenario.object().mass_g(), 200.0);
  EXPECT_DOUBLE_EQ(scenario.object().diameter_mm(), 47.0);
  const plant::PlantParams params = PlantParamsFromScenario(scenario);
  EXPECT_TRUE(params.object.present);
  EXPECT_DOUBLE_EQ(params.tentacle.max_rotation_deg, 600.0);
  EXPECT_EQ(params.seed, 200u);
  config::LoadTextFile(std::string(TENTACLE_SOURCE_DIR) + "/deploy/scenarios/grasp_90g.txtpb",
                       scenario);
  EXPECT_DOUBLE_EQ(scenario.object().mass_g(), 90.0);
  config::LoadTextFile(std::string(TENTACLE_SOURCE_DIR) + "/deploy/scenarios/free_coil.txtpb",
                       scenario);
  EXPECT_FALSE(scenario.object().present());
}

TEST(ScenarioFiles, ValidationNamesTheBadField) {
  config::Scenario scenario;
  scenario.mutable_object()->set_mass_g(-3.0);
  EXPECT_NE(ValidateForPlant(scenario).find("object.mass_g"), std::string::npos);
  scenario.mutable_object()->set_mass_g(200.0);
  scenario.mutable_object()->set_contact_motor_deg(700.0);
  EXPECT_NE(ValidateForPlant(scenario).find("object.contact_motor_deg"), std::string::npos);
}

}  // namespace
}  // namespace tentacle::sim_dynamixel
