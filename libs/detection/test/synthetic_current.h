// Seeded synthetic motor-current signals for the detector's tests and benchmark: a clean signal
// described as functions of time, plus Gaussian noise from std::mt19937 with a fixed seed, then
// quantised to the XM430's 2.69 mA Present Current unit, so every run sees the same samples.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "tentacle/detection/contact_detector.h"

namespace tentacle::detection::synthetic {

/// The XM430 reports Present Current in steps of 2.69 mA.
inline constexpr double kCurrentStepMa = 2.69;
/// Current while idle (torque on, not moving), mA.
inline constexpr double kIdleMa = 5.0;
/// Steady current at constant velocity against friction, mA (the paper's figure: flat, tens of mA).
inline constexpr double kMovingMa = 60.0;
/// Start transient: breakaway and acceleration, mA peak and time constant, s.
inline constexpr double kStartPeakMa = 80.0;
inline constexpr double kStartTauS = 0.03;

struct Sample {
  double t_s = 0.0;
  double current_ma = 0.0;
  double velocity_rad_s = 0.0;
};

struct Scenario {
  double rate_hz = 500.0;
  double duration_s = 4.0;
  double noise_ma = 5.0;  ///< standard deviation of the additive Gaussian noise
  bool quantize = true;
  std::uint32_t seed = 1;
  std::function<double(double)> current_ma;      ///< clean current at time t_s
  std::function<double(double)> velocity_rad_s;  ///< velocity at time t_s
};

inline std::vector<Sample> Render(const Scenario& scenario) {
  std::mt19937 rng(scenario.seed);
  std::normal_distribution<double> noise(0.0, scenario.noise_ma);
  const auto n = static_cast<std::size_t>(std::llround(scenario.duration_s * scenario.rate_hz));
  std::vector<Sample> samples(n);
  for (std::size_t i = 0; i < n; ++i) {
    Sample& s = samples[i];
    s.t_s = static_cast<double>(i) / scenario.rate_hz;
    double current = scenario.current_ma(s.t_s) + noise(rng);
    if (scenario.quantize) current = std::round(current / kCurrentStepMa) * kCurrentStepMa;
    s.current_ma = current;
    s.velocity_rad_s = scenario.velocity_rad_s(s.t_s);
  }
  return samples;
}

/// Current of a motion starting at `start_s`: idle before, then the start transient decaying to
/// the steady moving current.
inline double MotionCurrentMa(double t_s, double start_s) {
  if (t_s < start_s) return kIdleMa;
  return kMovingMa + kStartPeakMa * std::exp(-(t_s - start_s) / kStartTauS);
}

/// A contact: from `contact_s` the current rises at `rate_ma_s` until it has risen by
/// `plateau_ma` (the motor stalls against the object), then stays there.
inline double ContactRiseMa(double t_s, double contact_s, double rate_ma_s,
                            double plateau_ma = 800.0) {
  if (t_s <= contact_s) return 0.0;
  return std::min(rate_ma_s * (t_s - contact_s), plateau_ma);
}

/// Velocity `velocity_rad_s` inside [start_s, stop_s), 0 outside.
inline double Window(double t_s, double start_s, double stop_s, double velocity_rad_s) {
  return t_s >= start_s && t_s < stop_s ? velocity_rad_s : 0.0;
}

/// A user whose speed wanders with the EMG (two sines, phase from `seed`) from `start_s`, the
/// current following it through friction (30 mA per rad/s) and inertia (4 mA per rad/s^2), and
/// optionally a contact at `contact_s` rising at 1 A/s: the case motion compensation is for.
inline Scenario WanderingUser(std::uint32_t seed, bool contact, double start_s, double contact_s,
                              double duration_s, double rate_hz) {
  constexpr double kPi = 3.14159265358979323846;
  Scenario s;
  s.seed = seed;
  s.rate_hz = rate_hz;
  s.duration_s = duration_s;
  const double phase = 0.7 * seed;
  auto velocity = [=](double t) {
    if (t < start_s) return 0.0;
    return 3.0 + 1.5 * std::sin(2.0 * kPi * 0.8 * t + phase) +
           0.8 * std::sin(2.0 * kPi * 2.1 * t + 2.0 * phase);
  };
  auto acceleration = [=](double t) {
    if (t < start_s) return 0.0;
    return 1.5 * 2.0 * kPi * 0.8 * std::cos(2.0 * kPi * 0.8 * t + phase) +
           0.8 * 2.0 * kPi * 2.1 * std::cos(2.0 * kPi * 2.1 * t + 2.0 * phase);
  };
  s.velocity_rad_s = velocity;
  s.current_ma = [=](double t) {
    return MotionCurrentMa(t, start_s) + 30.0 * velocity(t) + 4.0 * acceleration(t) +
           (contact ? ContactRiseMa(t, contact_s, 1000.0) : 0.0);
  };
  return s;
}

/// Every detection a fresh detector with `config` reports over `samples`.
inline std::vector<Detection> Detect(const ContactDetectorConfig& config,
                                     const std::vector<Sample>& samples) {
  ContactDetector detector(config);
  std::vector<Detection> detections;
  for (const Sample& s : samples) {
    if (auto d = detector.Update(s.t_s, s.current_ma, s.velocity_rad_s)) detections.push_back(*d);
  }
  return detections;
}

}  // namespace tentacle::detection::synthetic
