// The plant against what the paper and the servo's specification say: free coiling draws a flat
// current, contact with an object a steep sustained rise that is steeper for heavier objects,
// the cable stalls at the mechanical limits with the current at the stall value, the velocity
// loop follows its goal within the torque-speed line, and a seed repeats the trace exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tentacle/plant/plant.h"

namespace tentacle::plant {
namespace {

constexpr double kDt = 1e-3;
constexpr double kPi = 3.14159265358979323846;

struct Sample {
  double t_s;
  double current_ma;
  double clean_ma;
  double coil_deg;
};

/// Coils at `speed_rad_s` (servo 1 reels in, servo 2 pays out) for `seconds`, sampling servo 1.
std::vector<Sample> Coil(Plant& plant, double speed_rad_s, double seconds) {
  std::vector<Sample> samples;
  std::array<MotorInput, 2> inputs{};
  inputs[0] = {true, speed_rad_s, 3209.0};
  inputs[1] = {true, -speed_rad_s, 3209.0};
  const int steps = static_cast<int>(seconds / kDt + 0.5);
  for (int i = 0; i < steps; ++i) {
    plant.Step(inputs, kDt);
    samples.push_back({plant.time_s(), plant.motor(0).current_ma, plant.motor(0).current_clean_ma,
                       plant.tentacle().coil_deg});
  }
  return samples;
}

struct Fit {
  double slope = 0.0;     // per second
  double residual = 0.0;  // RMS around the line
};

Fit LinearFit(const std::vector<Sample>& samples, double t0, double t1, bool clean = false) {
  double n = 0, st = 0, sy = 0, stt = 0, sty = 0;
  for (const auto& s : samples) {
    if (s.t_s < t0 || s.t_s > t1) continue;
    const double y = clean ? s.clean_ma : s.current_ma;
    n += 1;
    st += s.t_s;
    sy += y;
    stt += s.t_s * s.t_s;
    sty += s.t_s * y;
  }
  Fit fit;
  fit.slope = (n * sty - st * sy) / (n * stt - st * st);
  const double intercept = (sy - fit.slope * st) / n;
  double ss = 0;
  for (const auto& s : samples) {
    if (s.t_s < t0 || s.t_s > t1) continue;
    const double y = clean ? s.clean_ma : s.current_ma;
    const double r = y - (intercept + fit.slope * s.t_s);
    ss += r * r;
  }
  fit.residual = std::sqrt(ss / n);
  return fit;
}

PlantParams WithObject(double mass_g) {
  PlantParams params;
  params.object.present = true;
  params.object.mass_g = mass_g;
  params.object.contact_motor_deg = 350.0;
  return params;
}

double ContactTime(const std::vector<Sample>& samples) {
  for (const auto& s : samples) {
    if (s.coil_deg > 350.0) return s.t_s;
  }
  return std::nan("");
}

TEST(Plant, FreeCoilingCurrentIsFlat) {
  Plant plant(PlantParams{});
  const auto samples = Coil(plant, 1.0, 9.0);  // 516 degrees at 1 rad/s
  const Fit fit = LinearFit(samples, 0.5, 9.0);
  // Only the TPU core's bending adds load: 0.05 N m over 600 degrees, i.e. ~4 mA/s here.
  EXPECT_LT(std::abs(fit.slope), 10.0);
  // What is left is the sensor noise (8 mA RMS) and the 2.69 mA quantiser.
  EXPECT_LT(fit.residual, 10.0);
  EXPECT_GT(fit.residual, 6.0);
  // Baseline 60 mA + friction 12 mA/(rad/s) + the core.
  const Fit level = LinearFit(samples, 0.5, 1.0, true);
  EXPECT_NEAR(samples[700].clean_ma, 72.0 + 3.0, 4.0);
  EXPECT_LT(std::abs(level.slope), 10.0);
  EXPECT_FALSE(plant.tentacle().in_contact);
}

TEST(Plant, ContactRiseIsSteeperForHeavierObjects) {
  std::vector<double> rises;
  double free_slope = 0.0;
  for (double mass : {90.0, 200.0, 500.0}) {
    Plant plant(WithObject(mass));
    const auto samples = Coil(plant, 1.0, 8.0);
    const double t_contact = ContactTime(samples);
    ASSERT_TRUE(std::isfinite(t_contact)) << mass;
    EXPECT_NEAR(t_contact, 350.0 * kPi / 180.0 / 1.0, 0.1);
    free_slope = std::max(free_slope, std::abs(LinearFit(samples, 1.0, t_contact - 0.1).slope));
    // The rise in the half second after contact, and it keeps rising a second later.
    const Fit rise = LinearFit(samples, t_contact, t_contact + 0.5);
    const Fit later = LinearFit(samples, t_contact + 1.0, t_contact + 1.5);
    EXPECT_GT(later.slope, 0.1 * rise.slope) << mass << " g: the rise is not sustained";
    rises.push_back(rise.slope);
  }
  EXPECT_GT(rises[2], rises[1]);
  EXPECT_GT(rises[1], rises[0]);
  // 200 g: a steep rise against a flat baseline; 90 g: well under half of it.
  EXPECT_GT(rises[1], 30.0 * free_slope);
  EXPECT_GT(rises[1], 200.0);  // mA/s
  EXPECT_LT(rises[0], 0.45 * rises[1]);
}

TEST(Plant, ObjectTorqueFollowsTheDocumentedLaw) {
  ObjectParams object;
  object.present = true;
  object.mass_g = 200.0;
  TentacleParams tentacle;
  EXPECT_EQ(ObjectTorqueNm(object, tentacle, 0.0), 0.0);
  EXPECT_EQ(ObjectTorqueNm(object, tentacle, -10.0), 0.0);
  // h = 0.8, G mu m g (d / r) R = 2.5 x 0.785 N x 12 x 0.012 m = 0.2825 N m.
  const double scale = 0.8 * 2.5 * 0.4 * 0.2 * 9.81 * 12.0 * 0.012;
  EXPECT_NEAR(ObjectTorqueNm(object, tentacle, 30.0),
              scale * ((1.0 - std::exp(-1.0)) + 30.0 / 120.0), 1e-9);
  object.present = false;
  EXPECT_EQ(ObjectTorqueNm(object, tentacle, 30.0), 0.0);
}

TEST(Plant, StallsAtTheFullCoilStop) {
  Plant plant(PlantParams{});
  const auto samples = Coil(plant, 6.0, 4.0);
  EXPECT_LT(plant.tentacle().coil_deg, 615.0 + 1e-9);
  EXPECT_NEAR(plant.motor(0).position_rad * 180.0 / kPi, 615.0, 15.0);
  EXPECT_LT(std::abs(plant.motor(0).velocity_rad_s), 0.05);
  EXPECT_TRUE(plant.motor(0).torque_saturated);
  // The current sits at the stall current (2.3 A at 12 V, less the supply's sag) + baseline.
  EXPECT_GT(plant.motor(0).current_clean_ma, 0.95 * plant.motor(0).stall_current_ma);
  // The paying-out cable is slack: servo 2 runs free.
  EXPECT_LT(std::abs(plant.motor(1).current_clean_ma), 200.0);
}

TEST(Plant, UncoilingPastStraightStallsTheStraighteningCable) {
  Plant plant(PlantParams{});
  Coil(plant, -2.0, 1.5);
  EXPECT_EQ(plant.tentacle().coil_deg, 0.0);
  // Servo 2 reels in against a straight tentacle: it stalls within the cable's slack.
  EXPECT_LT(plant.motor(1).position_rad * 180.0 / kPi, 3.0 + 15.0);
  EXPECT_GT(plant.motor(1).current_clean_ma, 0.9 * plant.motor(1).stall_current_ma);
}

TEST(Plant, VelocityLoopFollowsTheGoalWithinTheMotorLimits) {
  Plant plant(PlantParams{});
  std::array<MotorInput, 2> inputs{};
  inputs[0] = {true, 2.0, 3209.0};
  inputs[1] = {true, -2.0, 3209.0};
  for (int i = 0; i < 30; ++i) plant.Step(inputs, kDt);
  EXPECT_NEAR(plant.motor(0).velocity_rad_s, 2.0 * (1.0 - std::exp(-1.0)), 0.08);
  for (int i = 0; i < 300; ++i) plant.Step(inputs, kDt);
  EXPECT_NEAR(plant.motor(0).velocity_rad_s, 2.0, 0.01);
  EXPECT_NEAR(plant.motor(1).velocity_rad_s, -2.0, 0.01);
  // Asked for more than the no-load speed (77 rpm = 8.06 rad/s): it stays below it.
  inputs[0].velocity_target_rad_s = 12.0;
  inputs[1].velocity_target_rad_s = -12.0;
  for (int i = 0; i < 500; ++i) plant.Step(inputs, kDt);
  EXPECT_LT(plant.motor(0).velocity_rad_s, 77.0 * 2.0 * kPi / 60.0);
  EXPECT_GT(plant.motor(0).velocity_rad_s, 6.0);
}

TEST(Plant, NoMotionAndNoCurrentWithTorqueOff) {
  Plant plant(PlantParams{});
  std::array<MotorInput, 2> inputs{};
  inputs[0] = {false, 3.0, 3209.0};
  for (int i = 0; i < 500; ++i) plant.Step(inputs, kDt);
  EXPECT_EQ(plant.motor(0).position_rad, 0.0);
  EXPECT_EQ(plant.motor(0).current_ma, 0.0);
}

TEST(Plant, CurrentIsQuantisedAndSeeded) {
  Plant a(WithObject(200.0));
  Plant b(WithObject(200.0));
  PlantParams other = WithObject(200.0);
  other.seed = 2;
  Plant c(other);
  const auto sa = Coil(a, 1.0, 1.0);
  const auto sb = Coil(b, 1.0, 1.0);
  const auto sc = Coil(c, 1.0, 1.0);
  int differences = 0;
  for (std::size_t i = 0; i < sa.size(); ++i) {
    ASSERT_EQ(sa[i].current_ma, sb[i].current_ma);
    differences += sa[i].current_ma != sc[i].current_ma;
    const double units = sa[i].current_ma / 2.69;
    EXPECT_NEAR(units, std::round(units), 1e-9);
  }
  EXPECT_GT(differences, 100);
}

TEST(Plant, RandomIsUniformAndGaussian) {
  Random random(7);
  double sum = 0, sum2 = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double g = random.Gaussian();
    sum += g;
    sum2 += g * g;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.02);
  EXPECT_NEAR(sum2 / n, 1.0, 0.02);
}

}  // namespace
}  // namespace tentacle::plant
