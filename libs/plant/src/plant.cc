// Time-stepped model of the two cable servos, the tentacle and the object.
#include "tentacle/plant/plant.h"

#include <algorithm>
#include <cmath>

namespace tentacle::plant {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kGravity_m_s2 = 9.81;
constexpr double kMaPerCurrentUnit = 2.69;  // Present Current(126) resolution
// With torque off the 212.6:1 gear stops the shaft within a few milliseconds and holds it.
constexpr double kFreeRunTimeConstant_s = 0.005;

double Rad(double deg) { return deg * kPi / 180.0; }
double Deg(double rad) { return rad * 180.0 / kPi; }

}  // namespace

Random::Random(std::uint64_t seed) : generator_(seed) {}

double Random::Gaussian() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u1 = Uniform();
  while (u1 <= 0.0) u1 = Uniform();
  const double u2 = Uniform();
  const double radius = std::sqrt(-2.0 * std::log(u1));
  spare_ = radius * std::sin(2.0 * kPi * u2);
  has_spare_ = true;
  return radius * std::cos(2.0 * kPi * u2);
}

double TorqueConstantNmPerA(const MotorParams& motor) {
  return motor.stall_torque_nm / motor.stall_current_a;
}

double ObjectTorqueNm(const ObjectParams& object, const TentacleParams& tentacle, double wrap_deg) {
  if (!object.present || wrap_deg <= 0.0 || object.mass_g <= 0.0) return 0.0;
  const double mass_kg = object.mass_g / 1000.0;
  // Drag of the object on the table, carried back to the base as a bending moment that the
  // coiling cable balances at its offset r; the spool turns that tension into torque at R.
  const double drag_n = object.friction_coefficient * mass_kg * kGravity_m_s2;
  const double cable_tension_n = drag_n * object.lever_arm_mm / tentacle.cable_offset_mm;
  const double spool_nm = cable_tension_n * tentacle.spool_radius_mm / 1000.0;
  const double m2 = object.mass_g * object.mass_g;
  const double hold = m2 / (m2 + object.hold_mass_g * object.hold_mass_g);
  const double shape =
      (1.0 - std::exp(-wrap_deg / object.take_up_deg)) + wrap_deg / object.sustained_deg;
  return hold * object.grip_factor * spool_nm * shape;
}

Plant::Plant(const PlantParams& params)
    : params_(params),
      random_(params.seed),
      kt_nm_per_a_(TorqueConstantNmPerA(params.motor)),
      ke_v_s_per_rad_(params.motor.rated_voltage_v /
                      (params.motor.no_load_speed_rpm * 2.0 * kPi / 60.0)),
      winding_resistance_ohm_(params.motor.rated_voltage_v / params.motor.stall_current_a),
      stop_high_rad_(Rad(params.tentacle.max_rotation_deg + params.tentacle.stop_margin_deg)),
      contact_rad_(Rad(params.object.contact_motor_deg)),
      slack_rad_(Rad(params.tentacle.cable_slack_deg)),
      core_nm_per_rad_(params.tentacle.core_torque_at_max_nm /
                       Rad(params.tentacle.max_rotation_deg)),
      voltage_v_(params.motor.supply_voltage_v) {
  for (std::size_t i = 0; i < state_.size(); ++i) {
    state_[i].temperature_c = params.motor.ambient_temperature_c;
    motors_[i].temperature_c = params.motor.ambient_temperature_c;
  }
}

void Plant::Step(const std::array<MotorInput, kMotors>& inputs, double dt_s) {
  const MotorParams& m = params_.motor;
  const TentacleParams& t = params_.tentacle;
  // The supply sags with the current both motors drew in the last step.
  voltage_v_ = m.supply_voltage_v -
               m.supply_resistance_ohm *
                   (std::abs(motors_[0].current_clean_ma) + std::abs(motors_[1].current_clean_ma)) /
                   1000.0;
  const double voltage_scale = voltage_v_ / m.rated_voltage_v;
  const double stall_nm = m.stall_torque_nm * voltage_scale;
  const double no_load_rad_s = voltage_v_ / ke_v_s_per_rad_;

  const double phi1 = state_[0].position_rad;
  const double phi2 = state_[1].position_rad;
  const double w1 = state_[0].velocity_rad_s;
  const double w2 = state_[1].velocity_rad_s;
  const double coil_rad = std::clamp(phi1, stop_low_rad_, stop_high_rad_);
  const bool coil_free = phi1 > stop_low_rad_ && phi1 < stop_high_rad_;
  const double coil_rate = coil_free ? w1 : 0.0;

  // Torque of the environment on each shaft, in the shaft's own sign.
  std::array<double, kMotors> env_nm{0.0, 0.0};
  if (phi1 > stop_high_rad_) {
    // Fully coiled: the segments are pressed together and the coiling cable stalls.
    env_nm[0] -=
        t.stop_stiffness_nm_per_rad * (phi1 - stop_high_rad_) + t.stop_damping_nm_s_per_rad * w1;
  }
  if (phi1 > stop_low_rad_) env_nm[0] -= core_nm_per_rad_ * coil_rad;
  const double wrap_deg = Deg(coil_rad - contact_rad_);
  const double object_nm = ObjectTorqueNm(params_.object, t, wrap_deg);
  if (phi1 > stop_low_rad_) env_nm[0] -= object_nm;
  // The paying-out cable: taut once servo 2 has reeled in more than the coil leaves it.
  const double stretch_rad = phi2 + coil_rad - slack_rad_;
  if (stretch_rad > 0.0) {
    const double tension_nm = std::max(0.0, t.stop_stiffness_nm_per_rad * stretch_rad +
                                                t.stop_damping_nm_s_per_rad * (w2 + coil_rate));
    env_nm[1] -= tension_nm;
    if (coil_free) env_nm[0] -= tension_nm;
  }

  const double friction_nm_per_rad_s = kt_nm_per_a_ * m.friction_current_ma_per_rad_s / 1000.0;
  for (std::size_t i = 0; i < state_.size(); ++i) {
    MotorStateInternal& s = state_[i];
    MotorOutput& out = motors_[i];
    const MotorInput& in = inputs[i];
    const double env = env_nm[i] - friction_nm_per_rad_s * s.velocity_rad_s;
    double torque_nm = 0.0;
    bool saturated = false;
    if (in.torque_enabled) {
      // An ideal PI velocity loop: first-order tracking of the trajectory with the load
      // compensated, within what the motor can give at this speed and current limit.
      const double accel_wanted =
          (in.velocity_target_rad_s - s.velocity_rad_s) / m.velocity_time_constant_s;
      const double wanted_nm = m.reflected_inertia_kg_m2 * accel_wanted - env;
      const double current_cap_nm = kt_nm_per_a_ * std::max(0.0, in.current_limit_ma) / 1000.0;
      const double w = s.velocity_rad_s;
      const double pos_cap = std::min(
          current_cap_nm, stall_nm * (w > 0.0 ? std::max(0.0, 1.0 - w / no_load_rad_s) : 1.0));
      const double neg_cap = std::min(
          current_cap_nm, stall_nm * (w < 0.0 ? std::max(0.0, 1.0 + w / no_load_rad_s) : 1.0));
      torque_nm = std::clamp(wanted_nm, -neg_cap, pos_cap);
      saturated = torque_nm != wanted_nm;
      s.velocity_rad_s += (torque_nm + env) / m.reflected_inertia_kg_m2 * dt_s;
    } else {
      s.velocity_rad_s *= std::exp(-dt_s / kFreeRunTimeConstant_s);
    }
    s.position_rad += s.velocity_rad_s * dt_s;

    double clean_ma = 0.0;
    double measured_ma = 0.0;
    if (in.torque_enabled) {
      const double direction = torque_nm != 0.0 ? std::copysign(1.0, torque_nm)
                                                : (in.velocity_target_rad_s < 0.0 ? -1.0 : 1.0);
      clean_ma = direction * m.baseline_current_ma + torque_nm / kt_nm_per_a_ * 1000.0;
      const double noisy = clean_ma + m.current_noise_ma * random_.Gaussian();
      measured_ma = std::round(noisy / kMaPerCurrentUnit) * kMaPerCurrentUnit;
    }
    const double power_w = (clean_ma / 1000.0) * (clean_ma / 1000.0) * winding_resistance_ohm_;
    s.temperature_c +=
        dt_s *
        (m.ambient_temperature_c + m.thermal_resistance_k_per_w * power_w - s.temperature_c) /
        m.thermal_time_constant_s;

    out.position_rad = s.position_rad;
    out.velocity_rad_s = s.velocity_rad_s;
    out.torque_nm = torque_nm;
    out.load_torque_nm = env;
    out.current_ma = measured_ma;
    out.current_clean_ma = clean_ma;
    out.stall_current_ma = m.stall_current_a * voltage_scale * 1000.0;
    out.pwm_fraction = std::clamp(
        (ke_v_s_per_rad_ * s.velocity_rad_s + winding_resistance_ohm_ * torque_nm / kt_nm_per_a_) /
            std::max(voltage_v_, 1.0),
        -1.0, 1.0);
    out.temperature_c = s.temperature_c;
    out.torque_saturated = saturated;
  }

  time_s_ += dt_s;
  const double coil_now = std::clamp(state_[0].position_rad, stop_low_rad_, stop_high_rad_);
  const bool in_contact = params_.object.present && coil_now > contact_rad_;
  contact_began_ = in_contact && !tentacle_.in_contact;
  contact_ended_ = !in_contact && tentacle_.in_contact;
  tentacle_.in_contact = in_contact;
  tentacle_.coil_deg = Deg(coil_now);
  tentacle_.turn_deg = tentacle_.coil_deg * t.spool_radius_mm / t.cable_offset_mm;
  tentacle_.wrap_deg = in_contact ? Deg(coil_now - contact_rad_) : 0.0;
  tentacle_.object_torque_nm = object_nm;
}

}  // namespace tentacle::plant
