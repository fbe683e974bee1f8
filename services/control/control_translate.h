// tentacle-control's edge: CalibrationRequest to the coordinator's Request, its status to
// CalibrationState, and the velocity law's direction to the IDL enum, in one place each.
#pragma once

#include <optional>

#include "calibrationPubSubTypes.h"
#include "controlPubSubTypes.h"
#include "tentacle/calibration/calibration_coordinator.h"
#include "tentacle/control/velocity_law.h"

namespace tentacle::calibration {

/// The request (none for a command this control does not know); a START carries the current
/// UTC date for its profile.
std::optional<Request> FromMsg(const msg::CalibrationRequest& r);
/// Fills `s` (reused, so a periodic status allocates nothing); the reason is cut to 255 bytes.
void ToMsg(const CalibrationStatus& status, msg::CalibrationState& s);

}  // namespace tentacle::calibration

namespace tentacle::control {

msg::Direction ToMsg(Direction d);

}  // namespace tentacle::control
