// The session's measurement rules (session_recorder.h).
#include "tentacle/session/session_recorder.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "tentacle/telemetry/latency_window.h"

namespace tentacle::session {
namespace {

constexpr double kNsPerMs = 1e6;
constexpr std::uint8_t kOverloadError = 0x20;  // Hardware Error Status(70), bit 5

bool Moving(double goal_velocity_rad_s) {
  return std::isfinite(goal_velocity_rad_s) && goal_velocity_rad_s != 0.0;
}

LatencyStatsMs Stats(std::vector<double> values_ms) {
  LatencyStatsMs stats;
  stats.count = values_ms.size();
  stats.p50_ms = telemetry::Quantile(values_ms, 0.5);
  stats.p99_ms = telemetry::Quantile(values_ms, 0.99);
  stats.max_ms = telemetry::Quantile(values_ms, 1.0);
  return stats;
}

// The baseline of endpoint `e` in `report` (the last match, as the endpoints are listed).
const telemetry::EndpointSnapshot* FindEndpoint(const telemetry::ProcessHealth& report,
                                                const telemetry::EndpointSnapshot& e) {
  const telemetry::EndpointSnapshot* found = nullptr;
  for (const auto& b : report.endpoints) {
    if (b.topic == e.topic && b.role == e.role) found = &b;
  }
  return found;
}

}  // namespace

SessionRecorder::SessionRecorder(SessionSetup setup) : setup_(std::move(setup)) {
  emg_to_bus_ms_.reserve(setup_.expected_bus_samples);
  hold_ma_.reserve(setup_.expected_bus_samples / 2);
}

void SessionRecorder::OnActivation(const ActivationSample& sample) {
  if (sample.intention && !intention_ && sample.calibrated) {
    pending_onset_origin_ns_ = sample.origin_time_ns;
  }
  intention_ = sample.intention;
  if (sample.uncoil && gripping_) {
    gripping_ = false;
    released_ = true;
  }
}

void SessionRecorder::OnMotor(const MotorSample& m) {
  const bool overload = (m.hardware_error & kOverloadError) != 0;
  bool& was_overloaded = overloaded_[m.motor_id];
  if (overload && !was_overloaded) ++servo_overloads_;
  was_overloaded = overload;
  if (m.motor_id != setup_.coiling_motor_id) return;
  const bool moving = Moving(m.goal_velocity_rad_s);
  if (pending_onset_origin_ns_ != 0 && moving && m.goal_write_time_ns >= pending_onset_origin_ns_) {
    response_ms_.push_back(static_cast<double>(m.goal_write_time_ns - pending_onset_origin_ns_) /
                           kNsPerMs);
    pending_onset_origin_ns_ = 0;
  }
  if (moving && m.origin_time_ns != 0 && m.goal_write_time_ns > m.origin_time_ns) {
    emg_to_bus_ms_.push_back(static_cast<double>(m.goal_write_time_ns - m.origin_time_ns) /
                             kNsPerMs);
  }
  max_rotation_deg_ = std::max(max_rotation_deg_, m.rotation_deg);  // NaN leaves it
  if (setup_.object_present && contact_time_ns_ == 0 &&
      m.rotation_deg >= setup_.contact_motor_deg && m.goal_velocity_rad_s > 0) {
    contact_time_ns_ = m.bus_time_ns;
  }
  if (gripping_ && std::isfinite(m.current_ma) && m.bus_time_ns >= detection_time_ns_) {
    grip_max_ma_ = std::max(grip_max_ma_, m.current_ma);
    if (!(m.goal_velocity_rad_s > 0.0)) holding_ = true;  // NaN counts as not coiling
    if (holding_) hold_ma_.push_back(m.current_ma);
  }
}

void SessionRecorder::OnContact(const ContactSample& c) {
  if (!c.detected) return;
  if (first_detection_ns_ == 0) {
    first_detection_ns_ = c.detection_time_ns;
    // The band's acknowledgement can reach this process before the detection does (two topics,
    // two paths): the cue frames acknowledged so far count too.
    for (const std::int64_t ack : early_cue_acks_) {
      if (ack >= first_detection_ns_) {
        cue_ack_ns_ = ack;
        break;
      }
    }
    early_cue_acks_.clear();
  }
  if (contact_time_ns_ != 0 && c.detection_time_ns >= contact_time_ns_) {
    if (detection_time_ns_ == 0 && !released_) {
      detection_time_ns_ = c.detection_time_ns;
      gripping_ = true;
    }
  } else {
    ++false_contacts_;
  }
}

void SessionRecorder::OnTentacleZone(int zone) { zones_.insert(zone); }

void SessionRecorder::OnTactors(const TactorSample& s) {
  int active = 0;
  for (std::size_t i = 0; i < s.count && i < TactorSample::kMaxTactors; ++i) {
    active += s.intensity[i] > 0.0F;
  }
  // The cue turns every tactor on: only the zone feedback tells how far the tentacle coiled.
  if (!s.contact_cue) max_active_tactors_ = std::max(max_active_tactors_, active);
  if (s.contact_cue && !in_cue_) ++contact_cues_;
  in_cue_ = s.contact_cue;
  if (s.contact_cue && cue_ack_ns_ == 0 && first_detection_ns_ != 0 &&
      s.ack_time_ns >= first_detection_ns_) {
    cue_ack_ns_ = s.ack_time_ns;
  }
  if (s.contact_cue && first_detection_ns_ == 0 && early_cue_acks_.size() < kMaxEarlyCueAcks) {
    early_cue_acks_.push_back(s.ack_time_ns);
  }
}

void SessionRecorder::OnHealth(telemetry::ProcessHealth report) {
  std::string name = report.process;
  health_now_[std::move(name)] = std::move(report);
}

void SessionRecorder::OnCalibration(const CalibrationSample& s) {
  if (s.phase == CalibrationPhase::kDone) channels_accepted_.insert(s.channel);
  if (s.user == setup_.user) {
    profile_ready_ = s.ready;
    if (!s.ready && !s.reason.empty()) load_reason_ = s.reason;
  }
  if (s.phase == CalibrationPhase::kRejected) {
    calibration_reason_ = "channel " + std::to_string(s.channel) + ": " + s.reason;
  }
}

Summary SessionRecorder::Summarize() const {
  Summary out;
  out.scenario = setup_.scenario;
  if (setup_.calibrates) {
    out.ready = static_cast<int>(channels_accepted_.size()) == setup_.channels;
    out.calibration = out.ready                      ? "accepted"
                      : !calibration_reason_.empty() ? "rejected"
                                                     : "not finished";
    out.calibration_reason = calibration_reason_;
  } else {
    out.ready = profile_ready_;
    out.calibration = profile_ready_ ? "stored profile" : "no profile";
    out.calibration_reason = load_reason_;
  }
  out.response_latency = Stats(response_ms_);
  out.response_latency_trials_ms = response_ms_;
  out.object_present = setup_.object_present;
  if (detection_time_ns_ != 0) {
    out.contact_detection_delay_ms =
        static_cast<double>(detection_time_ns_ - contact_time_ns_) / kNsPerMs;
  }
  out.false_contacts = false_contacts_;
  if (cue_ack_ns_ != 0) {
    out.contact_cue_latency_ms = static_cast<double>(cue_ack_ns_ - first_detection_ns_) / kNsPerMs;
  }
  out.contact_cues = contact_cues_;
  if (detection_time_ns_ != 0) {
    GripStats grip;
    grip.max_ma = grip_max_ma_;
    std::vector<double> hold_ma = hold_ma_;  // Quantile sorts
    if (!hold_ma.empty()) grip.steady_ma = telemetry::Quantile(hold_ma, 0.5);
    out.grip_current = grip;
  }
  out.servo_overloads = servo_overloads_;
  out.max_rotation_deg = max_rotation_deg_;
  out.zones_visited.assign(zones_.begin(), zones_.end());
  out.max_active_tactors = max_active_tactors_;
  // Per endpoint, so whoever has to chase a miss knows where. Losses while the rig was still
  // starting (a reader joining a stream mid-flight on a machine busy starting a dozen
  // processes) are reported apart.
  for (const auto& [name, now] : health_now_) {
    const auto start = health_start_.find(name);
    const bool same_process = start != health_start_.end() && start->second.pid == now.pid;
    for (const auto& e : now.endpoints) {
      const auto* before = same_process ? FindEndpoint(start->second, e) : nullptr;
      const std::uint64_t missed_before = before != nullptr ? before->deadline_missed_total : 0;
      const std::uint64_t lost_before = before != nullptr ? before->samples_lost_total : 0;
      const std::uint64_t missed =
          e.deadline_missed_total - std::min(missed_before, e.deadline_missed_total);
      const std::uint64_t lost = e.samples_lost_total - std::min(lost_before, e.samples_lost_total);
      const bool observer = std::find(setup_.observers.begin(), setup_.observers.end(), name) !=
                            setup_.observers.end();
      if (observer) {
        out.observer_deadline_misses_steady_state += missed;
        out.observer_samples_lost_steady_state += lost;
      } else {
        out.deadline_misses_steady_state += missed;
        out.samples_lost_steady_state += lost;
        out.samples_lost_including_startup += e.samples_lost_total;
      }
      if (missed == 0 && e.samples_lost_total == 0) continue;
      out.misses_by_endpoint.push_back({name, e.topic, e.role, missed, lost, e.samples_lost_total});
    }
  }
  out.emg_to_bus_latency = Stats(emg_to_bus_ms_);
  return out;
}

}  // namespace tentacle::session
