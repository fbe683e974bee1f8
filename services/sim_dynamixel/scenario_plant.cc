// Scenario -> plant parameters.
#include "scenario_plant.h"

#include <cmath>
#include <sstream>

#include "tentacle/geometry/design.h"

namespace tentacle::sim_dynamixel {
namespace {

std::string Bad(const char* field, double value, const char* why) {
  std::ostringstream out;
  out << field << ": " << value << " " << why;
  return out.str();
}

}  // namespace

std::string ValidateForPlant(const config::Scenario& scenario) {
  const auto& object = scenario.object();
  const auto& motor = scenario.motor();
  const double max_deg = geometry::ComputeDesign(geometry::DesignParams{}).max_motor_rotation_deg;
  if (!std::isfinite(object.mass_g()) || object.mass_g() < 0.0) {
    return Bad("object.mass_g", object.mass_g(), "is not a mass >= 0");
  }
  if (!std::isfinite(object.diameter_mm()) || object.diameter_mm() <= 0.0) {
    return Bad("object.diameter_mm", object.diameter_mm(), "is not a positive diameter");
  }
  if (!std::isfinite(object.contact_motor_deg()) || object.contact_motor_deg() <= 0.0 ||
      object.contact_motor_deg() >= max_deg) {
    return Bad("object.contact_motor_deg", object.contact_motor_deg(),
               "is not inside the coiling range (0, 600)");
  }
  if (!std::isfinite(object.friction_coefficient()) || object.friction_coefficient() < 0.0 ||
      object.friction_coefficient() > 2.0) {
    return Bad("object.friction_coefficient", object.friction_coefficient(), "is not in [0, 2]");
  }
  if (!std::isfinite(motor.baseline_current_ma()) || motor.baseline_current_ma() < 0.0 ||
      motor.baseline_current_ma() > 500.0) {
    return Bad("motor.baseline_current_ma", motor.baseline_current_ma(), "is not in [0, 500]");
  }
  if (!std::isfinite(motor.friction_current_ma_per_rad_s()) ||
      motor.friction_current_ma_per_rad_s() < 0.0) {
    return Bad("motor.friction_current_ma_per_rad_s", motor.friction_current_ma_per_rad_s(),
               "is negative");
  }
  if (!std::isfinite(motor.current_noise_ma()) || motor.current_noise_ma() < 0.0) {
    return Bad("motor.current_noise_ma", motor.current_noise_ma(), "is negative");
  }
  if (!std::isfinite(motor.supply_voltage_v()) || motor.supply_voltage_v() < 6.0 ||
      motor.supply_voltage_v() > 16.0) {
    return Bad("motor.supply_voltage_v", motor.supply_voltage_v(), "is not in [6, 16] V");
  }
  if (!std::isfinite(motor.temperature_c()) || motor.temperature_c() < -20.0 ||
      motor.temperature_c() > 70.0) {
    return Bad("motor.temperature_c", motor.temperature_c(), "is not in [-20, 70] C");
  }
  return {};
}

plant::PlantParams PlantParamsFromScenario(const config::Scenario& scenario) {
  plant::PlantParams params;
  const geometry::Design design = geometry::ComputeDesign(geometry::DesignParams{});
  params.tentacle.max_rotation_deg = design.max_motor_rotation_deg;
  params.tentacle.spool_radius_mm = design.params.pulley_radius_mm;
  params.tentacle.cable_offset_mm = design.params.cable_offset_mm;
  const auto& object = scenario.object();
  params.object.present = object.present();
  params.object.mass_g = object.mass_g();
  params.object.diameter_mm = object.diameter_mm();
  params.object.contact_motor_deg = object.contact_motor_deg();
  params.object.friction_coefficient = object.friction_coefficient();
  const auto& motor = scenario.motor();
  params.motor.baseline_current_ma = motor.baseline_current_ma();
  params.motor.friction_current_ma_per_rad_s = motor.friction_current_ma_per_rad_s();
  params.motor.current_noise_ma = motor.current_noise_ma();
  params.motor.supply_voltage_v = motor.supply_voltage_v();
  params.motor.ambient_temperature_c = motor.temperature_c();
  params.seed = scenario.seed();
  return params;
}

}  // namespace tentacle::sim_dynamixel
