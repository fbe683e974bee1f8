// IDL -> plain samples for tentacle-session (session_translate.h).
#include "session_translate.h"

#include <algorithm>
#include <iterator>

namespace tentacle::session {

ActivationSample FromMsg(const msg::Activation& a) {
  return {a.intention(), a.calibrated(), a.header().origin_time_ns()};
}

MotorSample FromMsg(const msg::MotorState& m) {
  MotorSample s;
  s.motor_id = m.motor_id();
  s.bus_time_ns = m.bus_time_ns();
  s.goal_write_time_ns = m.goal_write_time_ns();
  s.origin_time_ns = m.header().origin_time_ns();
  s.goal_velocity_rad_s = m.goal_velocity_rad_s();
  s.velocity_rad_s = m.velocity_rad_s();
  s.current_ma = m.current_ma();
  s.rotation_deg = m.rotation_deg();
  s.stop_reason = static_cast<int>(m.stop_reason());
  return s;
}

ContactSample FromMsg(const msg::ContactEvent& c) {
  return {c.kind() == msg::CONTACT_DETECTED, c.detection_time_ns()};
}

TactorSample FromMsg(const msg::TactorState& s) {
  TactorSample out;
  out.count = std::min<std::size_t>(s.tactor_count(), out.intensity.size());
  for (std::size_t i = 0; i < out.count; ++i) out.intensity[i] = s.intensity()[i];
  return out;
}

CalibrationSample FromMsg(const msg::CalibrationState& s) {
  // In the IDL's order; a value beyond it (a newer control) reads as idle.
  constexpr CalibrationPhase kPhases[] = {CalibrationPhase::kIdle, CalibrationPhase::kRest,
                                          CalibrationPhase::kContraction, CalibrationPhase::kDone,
                                          CalibrationPhase::kRejected};
  const auto phase = static_cast<std::size_t>(s.phase());
  return {phase < std::size(kPhases) ? kPhases[phase] : CalibrationPhase::kIdle, s.channel(),
          s.user().to_string(), s.ready(), s.reason().to_string()};
}

msg::CalibrationRequest StartRequest(const CalibrationStep& step, const std::string& user) {
  msg::CalibrationRequest request;
  request.command(msg::CALIBRATION_START);
  request.method(msg::CALIBRATION_MVC);
  request.user(user);
  request.channel(static_cast<std::uint8_t>(step.channel));
  request.rest_duration_s(static_cast<float>(step.rest_duration_s));
  request.contraction_duration_s(static_cast<float>(step.contraction_duration_s));
  request.reference_activation(1.0F);
  return request;
}

msg::CalibrationRequest LoadRequest(const std::string& user) {
  msg::CalibrationRequest request;
  request.command(msg::CALIBRATION_LOAD);
  request.user(user);
  return request;
}

}  // namespace tentacle::session
