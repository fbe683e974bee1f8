// Calibration translators (calibration.h).
#include "tentacle/translate/calibration.h"

#include <iterator>

namespace tentacle::translate {
namespace {

using calibration::Command;
using calibration::Method;
using calibration::Phase;

// Indexed by the plain enums, which list the IDL's values in the IDL's order.
constexpr msg::CalibrationCommand kCommands[] = {msg::CALIBRATION_START,
                                                 msg::CALIBRATION_NEXT_PHASE,
                                                 msg::CALIBRATION_CANCEL, msg::CALIBRATION_LOAD};
constexpr msg::CalibrationPhase kPhases[] = {
    msg::PHASE_IDLE, msg::PHASE_REST, msg::PHASE_CONTRACTION, msg::PHASE_DONE, msg::PHASE_REJECTED};
static_assert(std::size(kCommands) == static_cast<std::size_t>(Command::kLoad) + 1);
static_assert(std::size(kPhases) == static_cast<std::size_t>(Phase::kRejected) + 1);
static_assert(static_cast<int>(Command::kStart) == msg::CALIBRATION_START);
static_assert(static_cast<int>(Command::kNextPhase) == msg::CALIBRATION_NEXT_PHASE);
static_assert(static_cast<int>(Command::kCancel) == msg::CALIBRATION_CANCEL);
static_assert(static_cast<int>(Command::kLoad) == msg::CALIBRATION_LOAD);
static_assert(static_cast<int>(Phase::kIdle) == msg::PHASE_IDLE);
static_assert(static_cast<int>(Phase::kRest) == msg::PHASE_REST);
static_assert(static_cast<int>(Phase::kContraction) == msg::PHASE_CONTRACTION);
static_assert(static_cast<int>(Phase::kDone) == msg::PHASE_DONE);
static_assert(static_cast<int>(Phase::kRejected) == msg::PHASE_REJECTED);

msg::CalibrationMethod ToMsg(Method method) {
  return method == Method::kRvc ? msg::CALIBRATION_RVC : msg::CALIBRATION_MVC;
}

Method FromMsg(msg::CalibrationMethod method) {
  return method == msg::CALIBRATION_RVC ? Method::kRvc : Method::kMvc;
}

}  // namespace

void ToMsg(const calibration::Request& r, msg::CalibrationRequest& out) {
  out.command(kCommands[static_cast<std::size_t>(r.command)]);
  out.method(ToMsg(r.method));
  out.user(r.user);  // fixed_string<63>: a longer name is cut
  out.channel(static_cast<std::uint8_t>(r.channel));
  out.rest_duration_s(static_cast<float>(r.rest_duration_s));
  out.contraction_duration_s(static_cast<float>(r.contraction_duration_s));
  out.reference_activation(static_cast<float>(r.reference_activation));
}

std::optional<calibration::Request> FromMsg(const msg::CalibrationRequest& r) {
  const auto command = static_cast<std::size_t>(r.command());
  if (command >= std::size(kCommands)) return std::nullopt;
  calibration::Request out;
  out.command = static_cast<Command>(command);
  out.user = r.user().to_string();
  out.channel = r.channel();
  out.method = FromMsg(r.method());
  out.reference_activation = r.reference_activation();
  out.rest_duration_s = r.rest_duration_s();
  out.contraction_duration_s = r.contraction_duration_s();
  return out;
}

void ToMsg(const calibration::CalibrationStatus& in, msg::CalibrationState& out) {
  out.phase(kPhases[static_cast<std::size_t>(in.phase)]);
  out.method(ToMsg(in.method));
  out.user(in.user);  // fixed_string<63>: a longer name is cut
  out.channel(static_cast<std::uint8_t>(in.channel));
  out.phase_remaining_s(static_cast<float>(in.phase_remaining_s));
  out.rest_level(static_cast<float>(in.rest_level));
  out.reference_level(static_cast<float>(in.reference_level));
  out.reason(in.reason);  // fixed_string<255>: a longer reason is cut, nothing allocated
  out.ready(in.ready);
}

calibration::CalibrationStatus FromMsg(const msg::CalibrationState& s) {
  calibration::CalibrationStatus out;
  const auto phase = static_cast<std::size_t>(s.phase());
  out.phase = phase < std::size(kPhases) ? static_cast<Phase>(phase) : Phase::kIdle;
  out.method = FromMsg(s.method());
  out.user = s.user().to_string();
  out.channel = s.channel();
  out.phase_remaining_s = s.phase_remaining_s();
  out.rest_level = s.rest_level();
  out.reference_level = s.reference_level();
  out.reason = s.reason().to_string();
  out.ready = s.ready();
  return out;
}

}  // namespace tentacle::translate
