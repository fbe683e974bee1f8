// The response-time experiment's plan and analysis (response.h).
#include "tentacle/experiment/response.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "scenario_phases.h"
#include "tentacle/experiment/stats.h"
#include "tentacle/mcap/reader.h"
#include "tentacle/random/xoshiro256.h"
#include "tentacle/transport/decode.h"
#include "tentacle/transport/qos_table.h"

namespace tentacle::experiment {

namespace {

constexpr double kRest = 0.02;  // activation at rest (the scenarios' convention)

// One channel's timeline, phase after phase: rest fills up to each contraction.
class Timeline {
 public:
  Timeline(config::Scenario& scenario, int channel) : scenario_(scenario), channel_(channel) {}
  void Phase(const std::string& label, double duration_s, double start, double end) {
    AddPhase(scenario_, channel_, label, duration_s, start, end, &t_);
  }
  void RestUntil(double t_s) {
    if (t_s - t_ > 1e-9) Phase("rest", t_s - t_, kRest, kRest);
  }
  double t() const { return t_; }

 private:
  config::Scenario& scenario_;
  int channel_;
  double t_ = 0;
};

}  // namespace

const std::vector<ResponseConfiguration>& ResponseConfigurations() {
  static const std::vector<ResponseConfiguration> configurations = {
      {"one_channel_biceps",
       "the paper's: one channel (the biceps), motion as soon as the activation crosses the "
       "threshold (no flick window), direction reversed at the ends of travel",
       1,
       "velocity_law {\n  mode: ONE_CHANNEL\n  one_channel { toggle_burst_max_s: 0 }\n"
       "  limits { slow_margin_deg: 150 }\n}\nprofile_dir: \"${TENTACLE_RUN_DIR}/profiles\"\n"},
      {"one_channel_flick",
       "the shipped one-channel mode: a contraction moves only once it has lasted the 0.3 s "
       "flick window (shorter ones switch direction)",
       1,
       "velocity_law {\n  mode: ONE_CHANNEL\n  limits { slow_margin_deg: 150 }\n}\n"
       "profile_dir: \"${TENTACLE_RUN_DIR}/profiles\"\n"},
      {"two_channel", "two channels: the biceps coils, the triceps uncoils (the sim rig's default)",
       2,
       "velocity_law {\n  mode: TWO_CHANNEL\n  limits { slow_margin_deg: 150 }\n}\n"
       "profile_dir: \"${TENTACLE_RUN_DIR}/profiles\"\n"},
  };
  return configurations;
}

ResponsePlan PlanResponseTrials(const ResponseConfiguration& configuration, int trials,
                                std::uint64_t seed) {
  if (trials < 1) throw std::invalid_argument("trials must be at least 1");
  ResponsePlan plan;
  config::Scenario& s = plan.scenario;
  s.set_name("response_" + configuration.name);
  s.set_description("tentacle-experiment response: " + std::to_string(trials) +
                    " seeded contractions, " + configuration.name);
  s.set_seed(seed);
  s.set_calibration_rest_s(3);
  s.set_calibration_mvc_s(3);
  auto* emg = s.mutable_emg();
  emg->set_channel_count(static_cast<std::uint32_t>(configuration.channels));
  emg->set_mvc_amplitude_counts(120);
  emg->set_amplitude_fluctuation(0.1);
  s.mutable_object()->set_present(false);

  std::vector<Timeline> lines;
  for (int c = 0; c < configuration.channels; ++c) lines.emplace_back(s, c);
  // The calibration: channel 0 rests and contracts fully first, channel 1 after it.
  lines[0].Phase("rest", 3, kRest, kRest);
  lines[0].Phase("mvc", 3, 1.0, 1.0);
  double start_s = 10;
  if (configuration.channels > 1) {
    lines[1].Phase("rest", 9, kRest, kRest);
    lines[1].Phase("mvc", 3, 1.0, 1.0);
    start_s = 13;
  }

  random::Xoshiro256 rng(seed);
  const auto uniform = [&](double low, double high) { return low + (high - low) * rng.Uniform(); };
  double t = start_s;
  ResponseTrialPlan previous;
  for (int i = 0; i < trials; ++i) {
    ResponseTrialPlan trial;
    trial.index = i;
    trial.channel = configuration.channels > 1 ? i % 2 : 0;
    t += uniform(1.0, 1.8);
    trial.onset_s = t;
    if (trial.channel == 1) {  // the triceps undoes the biceps' coil with the same contraction
      trial.rise_s = previous.rise_s;
      trial.peak = previous.peak;
      trial.hold_s = previous.hold_s;
    } else {
      trial.rise_s = uniform(0.05, 0.30);
      trial.peak = uniform(0.45, 1.0);
      trial.hold_s = uniform(0.35, 0.60);
    }
    Timeline& line = lines[static_cast<std::size_t>(trial.channel)];
    line.RestUntil(t);
    line.Phase("contract", trial.rise_s, kRest, trial.peak);
    line.Phase("hold", trial.hold_s, trial.peak, trial.peak);
    line.Phase("relax", 0.1, trial.peak, kRest);
    t = line.t();
    plan.trials.push_back(trial);
    previous = trial;
  }
  for (Timeline& line : lines) line.RestUntil(t + 1.5);
  return plan;
}

std::vector<ResponseTrial> AnalyzeResponse(const std::vector<ResponseTrialPlan>& plan,
                                           std::int64_t zero_ns,
                                           const std::vector<ActivationSample>& activations,
                                           const std::vector<MotorSample>& motor) {
  std::vector<ResponseTrial> trials;
  const auto to_ns = [&](double s) {
    return zero_ns + static_cast<std::int64_t>(std::llround(s * 1e9));
  };
  for (std::size_t i = 0; i < plan.size(); ++i) {
    ResponseTrial trial;
    trial.plan = plan[i];
    const std::int64_t onset = to_ns(plan[i].onset_s);
    const std::int64_t end =
        i + 1 < plan.size() ? to_ns(plan[i + 1].onset_s) : onset + 3'000'000'000LL;
    trials.push_back(trial);
    ResponseTrial& t = trials.back();

    const auto crossing = std::find_if(activations.begin(), activations.end(), [&](const auto& a) {
      return a.origin_ns >= onset && a.origin_ns < end && a.intention;
    });
    if (crossing == activations.end()) {
      t.missing = "threshold";
      continue;
    }
    const std::int64_t crossed = crossing->origin_ns;
    std::int64_t goal_ns = 0;
    double sign = 0;
    for (const MotorSample& m : motor) {
      if (m.bus_ns < crossed || m.bus_ns >= end) continue;
      if (m.goal_rad_s != 0.0) {
        goal_ns = m.goal_write_ns >= crossed ? m.goal_write_ns : m.bus_ns;
        sign = m.goal_rad_s > 0 ? 1.0 : -1.0;
        break;
      }
    }
    if (goal_ns == 0) {
      t.missing = "goal";
      continue;
    }
    std::int64_t motion_ns = 0;
    for (const MotorSample& m : motor) {
      if (m.bus_ns <= goal_ns || m.bus_ns >= end) continue;
      if (m.velocity_rad_s * sign >= kMotionRadS) {
        motion_ns = m.bus_ns;
        break;
      }
    }
    if (motion_ns == 0) {
      t.missing = "motion";
      continue;
    }
    t.complete = true;
    t.onset_to_threshold_ms = static_cast<double>(crossed - onset) / 1e6;
    t.threshold_to_bus_ms = static_cast<double>(goal_ns - crossed) / 1e6;
    t.bus_to_motion_ms = static_cast<double>(motion_ns - goal_ns) / 1e6;
    t.threshold_to_motion_ms = static_cast<double>(motion_ns - crossed) / 1e6;
    t.onset_to_bus_ms = static_cast<double>(goal_ns - onset) / 1e6;
    t.onset_to_motion_ms = static_cast<double>(motion_ns - onset) / 1e6;
  }
  return trials;
}

const std::vector<std::pair<std::string, std::string>>& ResponseIntervals() {
  static const std::vector<std::pair<std::string, std::string>> intervals = {
      {"onset_to_threshold", "EMG onset -> activation over the threshold (the envelope's rise)"},
      {"threshold_to_bus", "threshold crossing -> goal velocity written on the bus"},
      {"bus_to_motion", "goal on the bus -> first motion of the shaft"},
      {"threshold_to_motion", "threshold crossing -> first motion of the shaft"},
      {"onset_to_bus", "EMG onset -> goal on the bus"},
      {"onset_to_motion", "EMG onset -> first motion of the shaft"},
  };
  return intervals;
}

nlohmann::json ResponseReport(const ResponseConfiguration& configuration,
                              const std::vector<ResponseTrial>& trials) {
  nlohmann::json out = {{"name", configuration.name},
                        {"description", configuration.description},
                        {"channels", configuration.channels}};
  nlohmann::json list = nlohmann::json::array();
  std::vector<std::vector<double>> values(ResponseIntervals().size());
  int complete = 0;
  for (const ResponseTrial& t : trials) {
    nlohmann::json j = {{"index", t.plan.index},     {"channel", t.plan.channel},
                        {"onset_s", t.plan.onset_s}, {"rise_s", t.plan.rise_s},
                        {"peak", t.plan.peak},       {"hold_s", t.plan.hold_s},
                        {"complete", t.complete}};
    if (!t.complete) {
      j["missing"] = t.missing;
    } else {
      ++complete;
      const double ms[] = {t.onset_to_threshold_ms,  t.threshold_to_bus_ms, t.bus_to_motion_ms,
                           t.threshold_to_motion_ms, t.onset_to_bus_ms,     t.onset_to_motion_ms};
      for (std::size_t k = 0; k < values.size(); ++k) {
        j[ResponseIntervals()[k].first + "_ms"] = ms[k];
        values[k].push_back(ms[k]);
      }
    }
    list.push_back(j);
  }
  out["trials"] = list;
  out["complete"] = complete;
  out["incomplete"] = static_cast<int>(trials.size()) - complete;
  nlohmann::json intervals = nlohmann::json::object();
  for (std::size_t k = 0; k < values.size(); ++k) {
    intervals[ResponseIntervals()[k].first] = ToJson(Describe(values[k]));
  }
  out["intervals"] = intervals;
  return out;
}

void ReadResponseSamples(const std::string& mcap_path, std::vector<ActivationSample>* activations,
                         std::vector<MotorSample>* motor) {
  mcap::Reader reader(mcap_path);
  std::uint16_t activation_channel = 0, motor_channel = 0;
  for (const auto& [id, channel] : reader.channels()) {
    if (channel.topic == transport::topic::kActivation) activation_channel = id;
    if (channel.topic == transport::topic::kMotorState) motor_channel = id;
  }
  if (activation_channel == 0 || motor_channel == 0) {
    throw std::runtime_error(mcap_path + ": no " +
                             std::string(activation_channel == 0 ? transport::topic::kActivation
                                                                 : transport::topic::kMotorState) +
                             " channel");
  }
  msg::Activation a;
  msg::MotorState m;
  reader.ForEachMessage([&](const mcap::MessageView& view) {
    if (view.channel_id == activation_channel &&
        transport::DecodePayload(view.data, view.size, a)) {
      activations->push_back({a.header().origin_time_ns(), a.intention()});
    } else if (view.channel_id == motor_channel &&
               transport::DecodePayload(view.data, view.size, m) && m.motor_id() == 1) {
      motor->push_back(
          {m.bus_time_ns(), m.goal_write_time_ns(), m.goal_velocity_rad_s(), m.velocity_rad_s()});
    }
    return true;
  });
  const auto by_origin = [](const auto& x, const auto& y) { return x.origin_ns < y.origin_ns; };
  std::stable_sort(activations->begin(), activations->end(), by_origin);
  const auto by_bus = [](const auto& x, const auto& y) { return x.bus_ns < y.bus_ns; };
  std::stable_sort(motor->begin(), motor->end(), by_bus);
}

}  // namespace tentacle::experiment
