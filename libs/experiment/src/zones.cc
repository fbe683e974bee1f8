// The zone-feedback experiment's plan and analysis (zones.h).
#include "tentacle/experiment/zones.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "scenario_phases.h"
#include "tentacle/experiment/stats.h"
#include "tentacle/mcap/reader.h"
#include "tentacle/random/xoshiro256.h"
#include "tentacle/transport/decode.h"
#include "tentacle/transport/qos_table.h"

namespace tentacle::experiment {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRest = 0.02;
constexpr double kMaxVelocityRadS = 7.9;  // the velocity law's default (docs/control.md)
constexpr double kThreshold = 0.3;
constexpr double kHoldS = 1.5;  // relaxed, the tentacle still: the participant answers
// Where each target zone's coil aims, degrees: the middle of zones 1 and 2, and zone 3 short
// of the last 150 degrees, where the velocity law slows the coil down.
constexpr double kAimDeg[] = {0, 105, 300, 470};

// The speed the velocity law gives the scenario's activation, times what the rig delivers of it:
// the calibrated activation of the simulated EMG runs below the scenario's effort (the MVC's
// reference is the 95th percentile of its envelope), and on the sim rig a 6-trial run
// (2026-12-25, seed 1) stopped at 0.68-0.77 of the planned rotation; 0.72 aims the coils.
constexpr double kDeliveredFraction = 0.72;
double Speed(double activation) {
  return kDeliveredFraction * kMaxVelocityRadS *
         std::min(1.0, (activation - kThreshold) / (1.0 - kThreshold));
}

}  // namespace

int ZoneOf(double rotation_deg) {
  if (rotation_deg < kZoneRestBandDeg) return 0;
  return std::min(kZoneCount, 1 + static_cast<int>(rotation_deg / kZoneWidthDeg));
}

std::vector<int> ZoneTargets(int trials, std::uint64_t seed) {
  std::vector<int> targets;
  for (int i = 0; i < trials; ++i) targets.push_back(1 + i % kZoneCount);
  random::Xoshiro256 rng(seed);
  for (std::size_t i = targets.size(); i > 1; --i) {
    const auto j = static_cast<std::size_t>(rng.Uniform() * static_cast<double>(i));
    std::swap(targets[i - 1], targets[std::min(j, i - 1)]);
  }
  return targets;
}

ZonePlan PlanZoneTrials(int trials, std::uint64_t seed) {
  if (trials < 1) throw std::invalid_argument("trials must be at least 1");
  ZonePlan plan;
  config::Scenario& s = plan.scenario;
  s.set_name("zones");
  s.set_description("tentacle-experiment zones: " + std::to_string(trials) +
                    " coils into randomised target zones, biceps coils, triceps uncoils");
  s.set_seed(seed);
  s.set_calibration_rest_s(3);
  s.set_calibration_mvc_s(3);
  auto* emg = s.mutable_emg();
  emg->set_channel_count(2);
  emg->set_mvc_amplitude_counts(120);
  emg->set_amplitude_fluctuation(0.1);
  s.mutable_object()->set_present(false);

  double t0 = 0, t1 = 0;  // the two channels' timelines
  AddPhase(s, 0, "rest", 3, kRest, kRest, &t0);
  AddPhase(s, 0, "mvc", 3, 1.0, 1.0, &t0);
  AddPhase(s, 1, "rest", 9, kRest, kRest, &t1);
  AddPhase(s, 1, "mvc", 3, 1.0, 1.0, &t1);
  AddPhase(s, 0, "rest", 7, kRest, kRest, &t0);

  const std::vector<int> targets = ZoneTargets(trials, seed);
  random::Xoshiro256 rng(seed ^ 0x5a5a5a5aULL);
  for (int i = 0; i < trials; ++i) {
    ZoneTrialPlan trial;
    trial.index = i;
    trial.target_zone = targets[static_cast<std::size_t>(i)];
    trial.activation = 0.65 + 0.2 * rng.Uniform();
    const double speed_deg_s = Speed(trial.activation) * 180.0 / kPi;
    // The servo's start (~20 ms) and the 50 ms ramps in and out.
    trial.coil_s = kAimDeg[trial.target_zone] / speed_deg_s + 0.02;
    trial.uncoil_s = trial.coil_s + 2.0;  // the last 150 degrees creep back to rest
    AddPhase(s, 0, "rest", 1.0 + 0.5 * rng.Uniform(), kRest, kRest, &t0);
    trial.onset_s = t0;
    AddPhase(s, 0, "contract", 0.05, kRest, trial.activation, &t0);
    AddPhase(s, 0, "coil", trial.coil_s, trial.activation, trial.activation, &t0);
    AddPhase(s, 0, "relax", 0.05, trial.activation, kRest, &t0);
    trial.stop_s = t0;
    AddPhase(s, 0, "hold", kHoldS, kRest, kRest, &t0);
    if (t0 > t1) AddPhase(s, 1, "rest", t0 - t1, kRest, kRest, &t1);
    AddPhase(s, 1, "uncoil", 0.05, kRest, trial.activation, &t1);
    AddPhase(s, 1, "uncoil", trial.uncoil_s, trial.activation, trial.activation, &t1);
    AddPhase(s, 1, "relax", 0.05, trial.activation, kRest, &t1);
    AddPhase(s, 1, "rest", 0.5, kRest, kRest, &t1);
    if (t1 > t0) AddPhase(s, 0, "rest", t1 - t0, kRest, kRest, &t0);
    plan.trials.push_back(trial);
  }
  AddPhase(s, 0, "rest", 1.0, kRest, kRest, &t0);
  AddPhase(s, 1, "rest", 1.0, kRest, kRest, &t1);
  return plan;
}

std::vector<TactorEvent> ReadTactorLog(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read the band's log " + path);
  std::vector<TactorEvent> events;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1 || line.empty()) continue;  // the header
    std::stringstream fields(line);
    std::string t, tactor, event, intensity;
    std::getline(fields, t, ',');
    std::getline(fields, tactor, ',');
    std::getline(fields, event, ',');
    std::getline(fields, intensity, ',');
    try {
      const auto dot = t.find('.');
      if (dot == std::string::npos) throw std::invalid_argument("no fraction");
      std::string micros = t.substr(dot + 1);
      micros.resize(6, '0');
      TactorEvent e;
      e.t_ns = std::stoll(t.substr(0, dot)) * 1'000'000'000LL + std::stoll(micros) * 1000LL;
      e.tactor = std::stoi(tactor);
      e.event = event;
      e.intensity = std::stoi(intensity);
      events.push_back(e);
    } catch (const std::exception&) {
      throw std::runtime_error(path + ":" + std::to_string(number) + ": malformed row '" + line +
                               "'");
    }
  }
  return events;
}

std::vector<BorderCrossing> ReferenceCrossings(const std::vector<RotationSample>& rotation) {
  std::vector<BorderCrossing> crossings;
  for (std::size_t i = 1; i < rotation.size(); ++i) {
    const RotationSample& a = rotation[i - 1];
    const RotationSample& b = rotation[i];
    for (int zone = 1; zone <= kZoneCount; ++zone) {
      const double border = zone == 1 ? kZoneRestBandDeg : kZoneWidthDeg * (zone - 1);
      if (a.rotation_deg < border && b.rotation_deg >= border) {
        const double f = (border - a.rotation_deg) / (b.rotation_deg - a.rotation_deg);
        crossings.push_back(
            {a.bus_ns + static_cast<std::int64_t>(f * static_cast<double>(b.bus_ns - a.bus_ns)),
             zone});
      }
    }
  }
  return crossings;
}

std::vector<ZoneTrial> AnalyzeZones(const std::vector<ZoneTrialPlan>& plan, std::int64_t zero_ns,
                                    const std::vector<RotationSample>& rotation,
                                    const std::vector<TactorEvent>& tactors) {
  const auto to_ns = [&](double s) {
    return zero_ns + static_cast<std::int64_t>(std::llround(s * 1e9));
  };
  const std::vector<BorderCrossing> crossings = ReferenceCrossings(rotation);
  std::vector<ZoneTrial> trials;
  for (const ZoneTrialPlan& p : plan) {
    ZoneTrial trial;
    trial.plan = p;
    trial.onsets_per_tactor.assign(kZoneCount, 0);
    const std::int64_t begin = to_ns(p.onset_s);
    const std::int64_t end = to_ns(p.stop_s + kHoldS);  // the uncoil starts here
    // The reference at the end of the hold: where the tentacle stopped.
    const auto last = std::find_if(rotation.rbegin(), rotation.rend(),
                                   [&](const RotationSample& r) { return r.bus_ns < end; });
    if (last == rotation.rend() || last->bus_ns < begin) {
      trial.missing = "rotation";
      trials.push_back(trial);
      continue;
    }
    trial.stop_rotation_deg = last->rotation_deg;
    trial.actual_zone = ZoneOf(last->rotation_deg);
    for (const TactorEvent& e : tactors) {
      if (e.event != "on" || e.t_ns < begin || e.t_ns >= end) continue;
      if (e.tactor >= 1 && e.tactor <= kZoneCount) ++trial.onsets_per_tactor[e.tactor - 1];
    }
    trial.answer =
        static_cast<int>(std::count_if(trial.onsets_per_tactor.begin(),
                                       trial.onsets_per_tactor.end(), [](int n) { return n > 0; }));
    trial.complete = true;
    for (const BorderCrossing& c : crossings) {
      if (c.t_ns < begin || c.t_ns >= end) continue;
      const auto onset = std::find_if(tactors.begin(), tactors.end(), [&](const TactorEvent& e) {
        return e.event == "on" && e.tactor == c.zone && e.t_ns >= c.t_ns - 20'000'000 &&
               e.t_ns < end;
      });
      if (onset == tactors.end()) {
        trial.complete = false;
        trial.missing = "onset of tactor " + std::to_string(c.zone);
        continue;
      }
      trial.onset_latency_ms.push_back(static_cast<double>(onset->t_ns - c.t_ns) / 1e6);
      trial.crossed_zones.push_back(c.zone);
    }
    trials.push_back(trial);
  }
  return trials;
}

nlohmann::json ZonesReport(const std::vector<ZoneTrial>& trials) {
  nlohmann::json list = nlohmann::json::array();
  std::vector<std::vector<double>> by_border(kZoneCount);
  std::vector<double> all;
  std::vector<std::vector<int>> confusion(kZoneCount + 1, std::vector<int>(kZoneCount + 1, 0));
  int correct = 0, on_target = 0, complete = 0, onsets = 0, entered = 0;
  for (const ZoneTrial& t : trials) {
    nlohmann::json j = {{"index", t.plan.index},
                        {"target_zone", t.plan.target_zone},
                        {"actual_zone", t.actual_zone},
                        {"stop_rotation_deg", t.stop_rotation_deg},
                        {"answer", t.answer},
                        {"correct", t.answer == t.actual_zone && t.actual_zone > 0},
                        {"onsets_per_tactor", t.onsets_per_tactor},
                        {"onset_latency_ms", t.onset_latency_ms},
                        {"crossed_zones", t.crossed_zones},
                        {"complete", t.complete}};
    if (!t.missing.empty()) j["missing"] = t.missing;
    list.push_back(j);
    if (t.complete) ++complete;
    if (t.answer == t.actual_zone && t.actual_zone > 0) ++correct;
    if (t.actual_zone == t.plan.target_zone) ++on_target;
    confusion[static_cast<std::size_t>(std::clamp(t.actual_zone, 0, kZoneCount))]
             [static_cast<std::size_t>(std::clamp(t.answer, 0, kZoneCount))]++;
    for (std::size_t k = 0; k < t.onset_latency_ms.size(); ++k) {
      by_border[static_cast<std::size_t>(t.crossed_zones[k] - 1)].push_back(t.onset_latency_ms[k]);
      all.push_back(t.onset_latency_ms[k]);
    }
    for (int n : t.onsets_per_tactor) onsets += n;
    entered += t.actual_zone;
  }
  nlohmann::json latency = {{"all", ToJson(Describe(all))}};
  const char* borders[] = {"rest_band_10deg", "border_200deg", "border_400deg"};
  for (int k = 0; k < kZoneCount; ++k) latency[borders[k]] = ToJson(Describe(by_border[k]));
  return {{"trials", list},
          {"complete", complete},
          {"correct", correct},
          {"on_target", on_target},
          {"confusion_actual_by_answer", confusion},
          {"latency_ms", latency},
          {"onsets", onsets},
          {"zones_entered", entered}};
}

std::vector<RotationSample> ReadRotation(const std::string& mcap_path) {
  mcap::Reader reader(mcap_path);
  std::uint16_t motor_channel = 0;
  for (const auto& [id, channel] : reader.channels()) {
    if (channel.topic == transport::topic::kMotorState) motor_channel = id;
  }
  if (motor_channel == 0) {
    throw std::runtime_error(mcap_path + ": no " + std::string(transport::topic::kMotorState) +
                             " channel");
  }
  std::vector<RotationSample> rotation;
  msg::MotorState m;
  reader.ForEachMessage([&](const mcap::MessageView& view) {
    if (view.channel_id == motor_channel && transport::DecodePayload(view.data, view.size, m) &&
        m.motor_id() == 1) {
      rotation.push_back({m.bus_time_ns(), m.rotation_deg()});
    }
    return true;
  });
  std::stable_sort(rotation.begin(), rotation.end(),
                   [](const auto& a, const auto& b) { return a.bus_ns < b.bus_ns; });
  return rotation;
}

}  // namespace tentacle::experiment
