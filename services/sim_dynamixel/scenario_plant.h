// From a tentacle.config.Scenario to the plant's parameters: its object, motor and seed sections
// (the phases drive the EMG simulator, not the servos), checked for values the model cannot use.
#pragma once

#include <string>

#include "tentacle/config/scenario.pb.h"
#include "tentacle/plant/plant.h"

namespace tentacle::sim_dynamixel {

/// Empty when the scenario's object and motor sections are usable, otherwise what is wrong
/// ("object.mass_g: -3 is negative").
std::string ValidateForPlant(const config::Scenario& scenario);

/// Plant parameters: the defaults of plant.h, overridden by the scenario; the maximum winding
/// rotation comes from the tentacle's design (libs/geometry, 600 degrees for the paper's device).
plant::PlantParams PlantParamsFromScenario(const config::Scenario& scenario);

}  // namespace tentacle::sim_dynamixel
