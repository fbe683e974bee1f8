// The offline run of tentacle-plant-trace, with control's velocity law and the shared low-pass.
#include "plant_trace_run.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "tentacle/control/velocity_law.h"
#include "tentacle/detection/low_pass.h"

namespace tentacle::sim_dynamixel {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kThreshold = 0.3f;  // paper: 30 % of MVC before anything moves
constexpr double kStepS = 1e-3;

// The paper's law as control runs it, with the direction given by the phase instead of by the
// user's flicks: two channels (coil, uncoil), a plain threshold (no release hysteresis) and hard
// travel limits (no slowing margin).
control::VelocityLawConfig LawConfig(const TraceOptions& options) {
  control::VelocityLawConfig config;
  config.mode = control::ChannelMode::kTwoChannel;
  config.max_velocity_rad_s = static_cast<float>(options.max_velocity_rad_s);
  config.intention.threshold = kThreshold;
  config.intention.hysteresis = 0.0f;
  config.limits.extended_rotation_deg = 0.0;
  config.limits.max_coil_rotation_deg = options.travel_limit_deg;
  config.limits.slow_margin_deg = 0.0;
  return config;
}

}  // namespace

Trace RunTrace(const config::Scenario& scenario, const plant::PlantParams& params,
               const TraceOptions& options) {
  plant::Plant plant(params);
  control::VelocityLaw law(LawConfig(options));
  detection::ButterworthLowPass low_pass(options.cutoff_hz, options.rate_hz);
  bool primed = false;
  Trace trace;
  trace.calibration_end_s = scenario.calibration_rest_s() + scenario.calibration_mvc_s();
  const int decimation =
      std::max(1, static_cast<int>(std::lround(1.0 / (options.rate_hz * kStepS))));
  double t_phase = 0.0;
  int step = 0;
  bool relax_seen = false;
  for (const auto& phase : scenario.phases()) {
    const double start = phase.start_activation();
    const double end = phase.has_end_activation() ? phase.end_activation() : start;
    const int steps = static_cast<int>(std::lround(phase.duration_s() / kStepS));
    if (!relax_seen && phase.label() == "relax" && t_phase > trace.calibration_end_s) {
      trace.plot_end_s = t_phase;
      relax_seen = true;
    }
    for (int i = 0; i < steps; ++i, ++step) {
      const double t = t_phase + i * kStepS;
      const double activation = start + (end - start) * i / std::max(1, steps);
      control::VelocityInput input;
      input.time_s = t;
      input.rotation_deg = plant.motor(0).position_rad * 180.0 / kPi;
      const bool still = phase.label() == "flick" || t < trace.calibration_end_s;
      if (!still) {
        input.activation[phase.label() == "uncoil" ? control::kUncoilChannel
                                                   : control::kCoilChannel] =
            static_cast<float>(activation);
      }
      const double goal = law.Update(input).velocity_rad_s;
      std::array<plant::MotorInput, 2> inputs{};
      inputs[0] = {true, goal, 3209.0};
      inputs[1] = {true, -goal, 3209.0};
      plant.Step(inputs, kStepS);
      if (plant.contact_began() && std::isnan(trace.contact_s)) trace.contact_s = t + kStepS;
      if (step % decimation == 0) {
        const auto& m = plant.motor(0);
        if (!primed) low_pass.Prime(m.current_ma);
        primed = true;
        trace.rows.push_back({t + kStepS, goal, m.position_rad * 180.0 / kPi, m.velocity_rad_s,
                              m.current_ma, low_pass.Step(m.current_ma), plant.motor(1).current_ma,
                              plant.tentacle().in_contact});
      }
    }
    t_phase += steps * kStepS;
  }
  if (!relax_seen) trace.plot_end_s = t_phase;
  return trace;
}

double MeanOver(const Trace& trace, double t0, double t1, bool filtered) {
  double sum = 0.0;
  int n = 0;
  for (const auto& r : trace.rows) {
    if (r.t_s >= t0 && r.t_s < t1) {
      sum += filtered ? r.filtered_ma : r.current_ma;
      ++n;
    }
  }
  return n > 0 ? sum / n : std::nan("");
}

double SlopeOver(const Trace& trace, double t0, double t1) {
  double n = 0, st = 0, sy = 0, stt = 0, sty = 0;
  for (const auto& r : trace.rows) {
    if (r.t_s < t0 || r.t_s >= t1) continue;
    n += 1;
    st += r.t_s;
    sy += r.current_ma;
    stt += r.t_s * r.t_s;
    sty += r.t_s * r.current_ma;
  }
  return (n * sty - st * sy) / (n * stt - st * st);
}

double NoiseOver(const Trace& trace, double t0, double t1) {
  double ss = 0;
  int n = 0;
  for (const auto& r : trace.rows) {
    if (r.t_s >= t0 && r.t_s < t1) {
      ss += (r.current_ma - r.filtered_ma) * (r.current_ma - r.filtered_ma);
      ++n;
    }
  }
  return n > 0 ? std::sqrt(ss / n) : 0.0;
}

}  // namespace tentacle::sim_dynamixel
