// IDL <-> plain values for tentacle-control (control_translate.h).
#include "control_translate.h"

#include <ctime>
#include <iterator>

namespace tentacle::calibration {
namespace {

std::string NowIso8601() {
  std::time_t now = std::time(nullptr);
  char buffer[32];
  std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return buffer;
}

}  // namespace

std::optional<Request> FromMsg(const msg::CalibrationRequest& r) {
  // In the IDL's order.
  constexpr Command kCommands[] = {Command::kStart, Command::kNextPhase, Command::kCancel,
                                   Command::kLoad};
  const auto command = static_cast<std::size_t>(r.command());
  if (command >= std::size(kCommands)) return std::nullopt;
  Request out;
  out.command = kCommands[command];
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
  // Indexed by Phase, which lists the IDL's phases in the IDL's order.
  constexpr msg::CalibrationPhase kPhases[] = {msg::PHASE_IDLE, msg::PHASE_REST,
                                               msg::PHASE_CONTRACTION, msg::PHASE_DONE,
                                               msg::PHASE_REJECTED};
  s.phase(kPhases[static_cast<std::size_t>(in.phase)]);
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
