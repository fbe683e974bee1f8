// IDL <-> plain values for tentacle-control (control_translate.h).
#include "control_translate.h"

#include <ctime>

namespace tentacle::calibration {
namespace {

std::string NowIso8601() {
  std::time_t now = std::time(nullptr);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buffer;
}

}  // namespace

Request FromMsg(const msg::CalibrationRequest& r) {
  Request out;
  switch (r.command()) {
    case msg::CALIBRATION_START:
      out.command = Command::kStart;
      break;
    case msg::CALIBRATION_NEXT_PHASE:
      out.command = Command::kNextPhase;
      break;
    case msg::CALIBRATION_CANCEL:
      out.command = Command::kCancel;
      break;
    case msg::CALIBRATION_LOAD:
      out.command = Command::kLoad;
      break;
  }
  out.user = r.user().to_string();
  out.channel = r.channel();
  out.method = r.method() == msg::CALIBRATION_RVC ? Method::kRvc : Method::kMvc;
  out.reference_activation = r.reference_activation();
  out.rest_duration_s = r.rest_duration_s();
  out.contraction_duration_s = r.contraction_duration_s();
  if (out.command == Command::kStart) out.date = NowIso8601();
  return out;
}

void ToMsg(const CalibrationStatus& in, msg::CalibrationState& s) {
  switch (in.phase) {
    case Phase::kIdle:
      s.phase(msg::PHASE_IDLE);
      break;
    case Phase::kRest:
      s.phase(msg::PHASE_REST);
      break;
    case Phase::kContraction:
      s.phase(msg::PHASE_CONTRACTION);
      break;
    case Phase::kDone:
      s.phase(msg::PHASE_DONE);
      break;
    case Phase::kRejected:
      s.phase(msg::PHASE_REJECTED);
      break;
  }
  s.method(in.method == Method::kRvc ? msg::CALIBRATION_RVC : msg::CALIBRATION_MVC);
  s.user(in.user);
  s.channel(static_cast<std::uint8_t>(in.channel));
  s.phase_remaining_s(static_cast<float>(in.phase_remaining_s));
  s.rest_level(static_cast<float>(in.rest_level));
  s.reference_level(static_cast<float>(in.reference_level));
  s.reason(in.reason);  // fixed_string<255>: a longer reason is cut, nothing allocated
  s.ready(in.ready);
}

}  // namespace tentacle::calibration

namespace tentacle::control {

msg::Direction ToMsg(Direction d) {
  switch (d) {
    case Direction::kCoil:
      return msg::DIRECTION_COIL;
    case Direction::kUncoil:
      return msg::DIRECTION_UNCOIL;
    default:
      return msg::DIRECTION_NONE;
  }
}

}  // namespace tentacle::control
