// The physical model behind the simulated servos: two XM430-W210 motors (velocity loop, torque-
// speed line, stall), the two cables that wind the tentacle (servo 1 reels in the coiling cable,
// servo 2 pays out the other), the hard mechanical stops, an object that the tentacle meets at a
// given coiling rotation, and the motor current the servo would report (baseline + friction +
// load + noise, quantised to 2.69 mA). Pure and deterministic: time advances only through
// Step(dt_s), randomness comes from the seed. docs/simulator-dynamixel.md derives every parameter.
//
// Sign convention: each servo's positive rotation reels its own cable in. Coiling = servo 1
// positive, servo 2 negative (paying out); the tentacle's coiling state is servo 1's rotation.
#pragma once

#include <array>
#include <cstdint>

#include "tentacle/random/xoshiro256.h"

namespace tentacle::plant {

/// One XM430-W210-R at its output shaft (after the 212.6:1 gear), from the e-manual's
/// specification at 12 V.
struct MotorParams {
  double rated_voltage_v = 12.0;
  double stall_torque_nm = 3.0;     ///< at rated voltage
  double stall_current_a = 2.3;     ///< at rated voltage
  double no_load_speed_rpm = 77.0;  ///< at rated voltage
  double supply_voltage_v = 12.0;   ///< torque and speed scale with it
  /// Velocity loop: the servo's PI loop tracks its velocity trajectory like a first-order lag.
  double velocity_time_constant_s = 0.030;
  /// Rotor inertia seen at the output (rotor ~0.45 g cm^2 times the gear ratio squared).
  double reflected_inertia_kg_m2 = 2.0e-3;
  double baseline_current_ma = 60.0;            ///< standstill, torque on
  double friction_current_ma_per_rad_s = 12.0;  ///< viscous: cables, bushings, gears
  double current_noise_ma = 8.0;                ///< RMS, before the 2.69 mA quantiser
  double ambient_temperature_c = 32.0;
  double thermal_resistance_k_per_w = 3.0;  ///< winding to ambient
  double thermal_time_constant_s = 200.0;
  double supply_resistance_ohm = 0.1;  ///< cable and supply: the voltage sags with load
};

/// The cable-driven tentacle (docs/geometry.md).
struct TentacleParams {
  double spool_radius_mm = 12.0;
  double cable_offset_mm = 10.0;
  /// Rotation at maximum winding (two turns): ComputeDesign(...).max_motor_rotation_deg.
  double max_rotation_deg = 600.0;
  /// Past max_rotation_deg + this the segments are pressed together and the cable stalls.
  double stop_margin_deg = 15.0;
  /// Stiffness and damping of a stop or of a taut antagonist cable, at the spool.
  double stop_stiffness_nm_per_rad = 20.0;
  double stop_damping_nm_s_per_rad = 0.2;
  /// Slack of the paying-out cable before it goes taut, degrees of spool rotation.
  double cable_slack_deg = 3.0;
  /// Torque to bend the TPU core to maximum winding; grows linearly with the coiling rotation.
  double core_torque_at_max_nm = 0.05;
};

/// The object and the load it puts on the coiling cable (see ObjectTorqueNm).
struct ObjectParams {
  bool present = false;
  double mass_g = 200.0;
  double diameter_mm = 47.0;
  double contact_motor_deg = 350.0;   ///< coiling rotation at which the tentacle meets it
  double friction_coefficient = 0.4;  ///< object on the table
  /// Effective lever from the cable's working sections to the object's centre.
  double lever_arm_mm = 120.0;
  /// Squeeze needed to drag the object by friction between tentacle and object, as a multiple of
  /// the drag: 1 + 1 / mu_grip with mu_grip ~ 0.7 for TPU on a plastic cylinder.
  double grip_factor = 2.5;
  /// Wrap over which the tentacle's compliance (TPU segments, cable stretch) takes up the grip.
  double take_up_deg = 30.0;
  /// Wrap over which the sustained part of the load grows by one drag load (the wrapped arc
  /// grows and the object is drawn towards the base).
  double sustained_deg = 120.0;
  /// Mass at which half of the tentacle's push is resisted by the object instead of pushing it
  /// away (below it the object slides or rolls off the closing tip).
  double hold_mass_g = 100.0;
};

struct PlantParams {
  MotorParams motor;
  TentacleParams tentacle;
  ObjectParams object;
  std::uint64_t seed = 1;
};

/// What a servo's firmware asks of its motor for the next step.
struct MotorInput {
  bool torque_enabled = false;
  double velocity_target_rad_s = 0.0;  ///< the servo's velocity trajectory
  double current_limit_ma = 3209.0;    ///< Current Limit(38) (1193 x 2.69 mA by default)
};

/// One motor after a step.
struct MotorOutput {
  double position_rad = 0.0;  ///< shaft rotation since power-up (0 = tentacle at rest)
  double velocity_rad_s = 0.0;
  double torque_nm = 0.0;         ///< motor torque at the output (signed)
  double load_torque_nm = 0.0;    ///< torque of the environment on the shaft (signed)
  double current_ma = 0.0;        ///< signed, with noise, quantised to 2.69 mA
  double current_clean_ma = 0.0;  ///< the same without noise and quantisation
  double stall_current_ma = 0.0;  ///< at the present supply voltage
  double pwm_fraction = 0.0;      ///< -1..1 of the supply
  double temperature_c = 0.0;
  bool torque_saturated = false;  ///< the velocity loop asks for more than the motor gives
};

struct TentacleState {
  double coil_deg = 0.0;  ///< coiling rotation (servo 1), clamped to the stops
  double turn_deg = 0.0;  ///< tangent turn base -> tip: coil_deg * R / r
  bool in_contact = false;
  double wrap_deg = 0.0;  ///< coiling rotation beyond the contact point
  double object_torque_nm = 0.0;
};

/// Load torque of the object on the coiling spool after `wrap_deg` of coiling past contact, N m:
///   h(m) G mu m g (d / r) R [(1 - exp(-wrap / take_up)) + wrap / sustained],
///   h(m) = m^2 / (m^2 + m_hold^2).
/// Zero for wrap_deg <= 0 or no object.
double ObjectTorqueNm(const ObjectParams& object, const TentacleParams& tentacle, double wrap_deg);

/// Output torque constant, N m / A (3.0 N m / 2.3 A = 1.30 at 12 V).
double TorqueConstantNmPerA(const MotorParams& motor);

/// Small deterministic generator (random::Xoshiro256: xoshiro256** seeded by splitmix64) with
/// Gaussian samples, so a seed gives the same trace with any standard library.
class Random {
 public:
  explicit Random(std::uint64_t seed);
  std::uint64_t Next() { return generator_.Next(); }
  double Uniform() { return generator_.Uniform(); }  ///< [0, 1)
  double Gaussian();                                 ///< standard normal (Box-Muller)

 private:
  random::Xoshiro256 generator_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

class Plant {
 public:
  static constexpr int kMotors = 2;

  explicit Plant(const PlantParams& params);

  /// Advances the model by dt_s (e.g. 0.001). No allocation.
  void Step(const std::array<MotorInput, kMotors>& inputs, double dt_s);

  const MotorOutput& motor(int index) const { return motors_[static_cast<std::size_t>(index)]; }
  const TentacleState& tentacle() const { return tentacle_; }
  const PlantParams& params() const { return params_; }
  double time_s() const { return time_s_; }
  double supply_voltage_v() const { return voltage_v_; }

  /// True when the last Step() brought the tentacle onto / off the object.
  bool contact_began() const { return contact_began_; }
  bool contact_ended() const { return contact_ended_; }

 private:
  struct MotorStateInternal {
    double position_rad = 0.0;
    double velocity_rad_s = 0.0;
    double temperature_c = 0.0;
  };

  PlantParams params_;
  Random random_;
  double kt_nm_per_a_;
  double ke_v_s_per_rad_;
  double winding_resistance_ohm_;
  double stop_low_rad_ = 0.0;
  double stop_high_rad_;
  double contact_rad_;
  double slack_rad_;
  double core_nm_per_rad_;
  std::array<MotorStateInternal, kMotors> state_{};
  std::array<MotorOutput, kMotors> motors_{};
  TentacleState tentacle_;
  double time_s_ = 0.0;
  double voltage_v_;
  bool contact_began_ = false;
  bool contact_ended_ = false;
};

}  // namespace tentacle::plant
