#include "tentacle/dashboard/model.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "tentacle/detection/motor_feed.h"

namespace tentacle::dashboard {
namespace {

double Seconds(std::int64_t ns) { return static_cast<double>(ns) / 1e9; }

// Finite or null: nlohmann writes NaN as null anyway; this keeps the intent visible.
nlohmann::json Number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

const char* DirectionName(msg::Direction d) {
  switch (d) {
    case msg::DIRECTION_COIL:
      return "coil";
    case msg::DIRECTION_UNCOIL:
      return "uncoil";
    default:
      return "none";
  }
}

const char* GripName(msg::GripPhase g) {
  switch (g) {
    case msg::GRIP_SQUEEZE:
      return "squeeze";
    case msg::GRIP_HOLD:
      return "hold";
    default:
      return "free";
  }
}

const char* LifecycleName(msg::ActuatorLifecycle l) {
  switch (l) {
    case msg::ACTUATOR_UNCONFIGURED:
      return "unconfigured";
    case msg::ACTUATOR_INACTIVE:
      return "inactive";
    case msg::ACTUATOR_ACTIVE:
      return "active";
    default:
      return "fault";
  }
}

const char* StopReasonName(msg::StopReason r) {
  switch (r) {
    case msg::STOP_NONE:
      return "none";
    case msg::STOP_NO_COMMAND:
      return "no command";
    case msg::STOP_COMMAND_STALE:
      return "command stale";
    case msg::STOP_CONTROL_LOST:
      return "control lost";
    case msg::STOP_MAX_COILING:
      return "max coiling";
    case msg::STOP_FULL_EXTENSION:
      return "full extension";
    case msg::STOP_DISABLED:
      return "disabled";
    default:
      return "not active";
  }
}

const char* PhaseName(msg::CalibrationPhase p) {
  switch (p) {
    case msg::PHASE_IDLE:
      return "idle";
    case msg::PHASE_REST:
      return "rest";
    case msg::PHASE_CONTRACTION:
      return "contraction";
    case msg::PHASE_DONE:
      return "done";
    default:
      return "rejected";
  }
}

}  // namespace

DashboardModel::DashboardModel(ModelOptions options) : options_(std::move(options)) { Clear(); }

void DashboardModel::Clear() {
  series_.clear();
  detectors_.clear();
  if (options_.detector) {
    for (int id : options_.detector_motors) {
      detectors_.emplace(id, detection::ContactDetector(*options_.detector));
    }
  }
  detector_start_ns_ = 0;
  contacts_ = nlohmann::json::array();
  state_ = nlohmann::json::object();
  health_fresh_ = false;
}

Series& DashboardModel::SeriesOf(const std::string& name) {
  auto it = series_.find(name);
  if (it == series_.end()) it = series_.emplace(name, Series(options_.bucket_s)).first;
  return it->second;
}

void DashboardModel::OnEmgFrame(const msg::EmgFrame& f) {
  Count("emg_raw");
  const int channels = std::min<int>(f.channel_count(), 16);
  const int per_channel = f.samples_per_channel();
  if (channels < 1 || per_channel < 1 || channels * per_channel > 64 || f.sample_rate_hz() == 0) {
    return;
  }
  // origin_time_ns is the newest sample's acquisition; the others came one period apart.
  const double newest = Seconds(f.header().origin_time_ns());
  const double period = 1.0 / f.sample_rate_hz();
  for (int c = 0; c < channels; ++c) {
    Series& s = SeriesOf("emg.raw." + std::to_string(c));
    for (int k = 0; k < per_channel; ++k) {
      s.Add(newest - (per_channel - 1 - k) * period, f.samples_raw()[k * channels + c]);
    }
  }
  state_["emg"]["channels"] = channels;
  state_["emg"]["rate_hz"] = f.sample_rate_hz();
  state_["emg"]["adc_bits"] = f.adc_bits();
}

void DashboardModel::OnEnvelope(const msg::EmgEnvelope& e) {
  Count("emg_envelope");
  const int channels = std::min<int>(e.channel_count(), 16);
  const double t = Seconds(e.header().origin_time_ns());
  nlohmann::json saturated = nlohmann::json::array();
  for (int c = 0; c < channels; ++c) {
    SeriesOf("emg.envelope." + std::to_string(c)).Add(t, e.envelope()[c]);
    saturated.push_back(e.saturated()[c]);
  }
  state_["emg"]["saturated"] = std::move(saturated);
}

void DashboardModel::OnActivation(const msg::Activation& a) {
  Count("activation");
  const int channels = std::min<int>(a.channel_count(), 16);
  const double t = Seconds(a.header().source_time_ns());
  nlohmann::json values = nlohmann::json::array();
  for (int c = 0; c < channels; ++c) {
    SeriesOf("activation." + std::to_string(c)).Add(t, a.activation()[c]);
    values.push_back(Number(a.activation()[c]));
  }
  SeriesOf("intention").Add(t, a.intention() ? 1.0 : 0.0);
  SeriesOf("threshold").Add(t, a.threshold());
  state_["activation"] = {{"values", std::move(values)},
                          {"threshold", Number(a.threshold())},
                          {"intention", a.intention()},
                          {"direction", DirectionName(a.direction())},
                          {"calibrated", a.calibrated()}};
}

void DashboardModel::OnVelocity(const msg::VelocityCommand& v) {
  Count("velocity_command");
  SeriesOf("velocity").Add(Seconds(v.header().source_time_ns()), v.velocity_rad_s());
  state_["velocity"] = {{"rad_s", Number(v.velocity_rad_s())},
                        {"direction", DirectionName(v.direction())},
                        {"enable", v.enable()},
                        {"grip", GripName(v.grip())},
                        {"grip_current_ma", Number(v.grip_current_ma())}};
}

void DashboardModel::OnMotorState(const msg::MotorState& m) {
  Count("motor_state");
  const int id = m.motor_id();
  const std::string prefix = "motor." + std::to_string(id) + ".";
  const std::int64_t bus_ns = m.bus_time_ns() != 0 ? m.bus_time_ns() : m.header().source_time_ns();
  const double t = Seconds(bus_ns);
  SeriesOf(prefix + "current").Add(t, m.current_ma());
  nlohmann::json motor = {{"id", id},
                          {"lifecycle", LifecycleName(m.lifecycle())},
                          {"torque", m.torque_enabled()},
                          {"current_ma", Number(m.current_ma())},
                          {"velocity_rad_s", Number(m.velocity_rad_s())},
                          {"goal_velocity_rad_s", Number(m.goal_velocity_rad_s())},
                          {"rotation_deg", Number(m.rotation_deg())},
                          {"temperature_c", Number(m.temperature_c())},
                          {"hardware_error", m.hardware_error()},
                          {"stop_reason", StopReasonName(m.stop_reason())}};
  const auto detector = detectors_.find(id);
  if (detector != detectors_.end() && m.bus_time_ns() != 0) {
    if (detector_start_ns_ == 0) detector_start_ns_ = m.bus_time_ns();
    detection::ContactDetector& d = detector->second;
    detection::FeedMotorState(d, detector_start_ns_, m.bus_time_ns(), m.current_ma(),
                              m.goal_velocity_rad_s(), m.velocity_rad_s(), options_.coil_only);
    const bool comparing =
        d.phase() == detection::Phase::kArmed || d.phase() == detection::Phase::kDetected;
    // The slope the rule compares (the residual with motion compensation), and the threshold of
    // the motion, drawn while the detector is armed (before, neither is what the rule uses).
    if (comparing) {
      SeriesOf(prefix + "slope").Add(t, d.compared_ma_s());
      SeriesOf(prefix + "threshold").Add(t, d.threshold_ma_s());
    }
    motor["detector"] = {{"phase", detection::PhaseName(d.phase())},
                         {"slope_ma_s", Number(d.compared_ma_s())},
                         {"threshold_ma_s", Number(d.threshold_ma_s())}};
  }
  state_["motors"][std::to_string(id)] = std::move(motor);
}

void DashboardModel::OnContact(const msg::ContactEvent& e) {
  Count("contact");
  const bool detected = e.kind() == msg::CONTACT_DETECTED;
  contacts_.push_back({{"t", Seconds(e.detection_time_ns())},
                       {"motor", e.motor_id()},
                       {"kind", detected ? "detected" : "released"},
                       {"slope_ma_s", Number(e.slope_ma_s())},
                       {"threshold_ma_s", Number(e.threshold_ma_s())},
                       {"rotation_deg", Number(e.motor_rotation_deg())}});
  if (detected) state_["last_contact"] = contacts_.back();
}

void DashboardModel::OnTactorState(const msg::TactorState& s) {
  Count("tactor_state");
  const int count = std::min<int>(s.tactor_count(), 8);
  nlohmann::json intensity = nlohmann::json::array();
  for (int i = 0; i < count; ++i) intensity.push_back(Number(s.intensity()[i]));
  auto& tactors = state_["tactors"];
  tactors["count"] = count;
  tactors["intensity"] = std::move(intensity);
  tactors["connected"] = s.band_connected();
  tactors["contact_cue"] = s.contact_cue();
}

void DashboardModel::OnTentacleState(const msg::TentacleState& s) {
  Count("tentacle_state");
  const int n = std::min<int>(s.point_count(), 64);
  nlohmann::json x = nlohmann::json::array(), y = nlohmann::json::array();
  for (int i = 0; i < n; ++i) {
    x.push_back(std::round(s.x_mm()[i] * 10.0F) / 10.0);
    y.push_back(std::round(s.y_mm()[i] * 10.0F) / 10.0);
  }
  state_["shape"] = {{"x_mm", std::move(x)},
                     {"y_mm", std::move(y)},
                     {"rotation_deg", Number(s.motor_rotation_deg())},
                     {"tip_mm", {Number(s.tip_x_mm()), Number(s.tip_y_mm())}},
                     {"cable_pull_mm", Number(s.cable_pull_mm())},
                     {"at_max_coiling", s.at_max_coiling()},
                     {"at_full_extension", s.at_full_extension()}};
  state_["tactors"]["zone"] = s.zone();
  state_["tactors"]["zone_count"] = s.zone_count();
}

void DashboardModel::OnCalibrationState(const msg::CalibrationState& c) {
  Count("calibration_state");
  state_["calibration"] = {{"phase", PhaseName(c.phase())},
                           {"method", c.method() == msg::CALIBRATION_RVC ? "RVC" : "MVC"},
                           {"user", c.user()},
                           {"channel", c.channel()},
                           {"remaining_s", Number(c.phase_remaining_s())},
                           {"rest_level", Number(c.rest_level())},
                           {"reference_level", Number(c.reference_level())},
                           {"reason", c.reason()},
                           {"ready", c.ready()}};
}

void DashboardModel::SetHealth(nlohmann::json health) {
  health_ = std::move(health);
  health_fresh_ = true;
}

nlohmann::json DashboardModel::TakeFrame(double now_s) {
  nlohmann::json frame;
  frame["time"] = now_s;
  nlohmann::json& series = frame["series"] = nlohmann::json::object();
  std::vector<double> t, v;
  for (auto& [name, s] : series_) {
    t.clear();
    v.clear();
    s.Drain(now_s, t, v);
    if (t.empty()) continue;
    // Milliseconds are the plots' resolution: 4 decimals of a second keep the frames small.
    for (double& x : t) x = std::round(x * 1e4) / 1e4;
    series[name] = {{"t", t}, {"v", v}};
  }
  frame["contacts"] = std::exchange(contacts_, nlohmann::json::array());
  frame["state"] = state_;
  if (health_fresh_) {
    frame["health"] = health_;
    health_fresh_ = false;
  }
  return frame;
}

}  // namespace tentacle::dashboard
