// CalibrationRequest <-> calibration::Request and CalibrationState <->
// calibration::CalibrationStatus (libs/calibration's coordinator's own structs): tentaclectl and
// the session write requests and read the state, control reads requests and writes the state.
#pragma once

#include <optional>

#include "calibrationPubSubTypes.h"
#include "tentacle/calibration/calibration_coordinator.h"

namespace tentacle::translate {

/// The IDL bounds of the strings: longer ones are cut to them (nothing allocated).
inline constexpr std::size_t kMaxUserLength = 63;
inline constexpr std::size_t kMaxReasonLength = 255;

/// Fills every field of `out` but the header.
void ToMsg(const calibration::Request& request, msg::CalibrationRequest& out);
/// None for a command beyond the IDL's (a newer tentaclectl). The date is left empty: it is the
/// receiver's clock that stamps a profile.
std::optional<calibration::Request> FromMsg(const msg::CalibrationRequest& request);

/// Fills every field of `out` but the header (reused, so a periodic status allocates nothing).
void ToMsg(const calibration::CalibrationStatus& status, msg::CalibrationState& out);
/// A phase beyond the IDL's (a newer control) reads as kIdle.
calibration::CalibrationStatus FromMsg(const msg::CalibrationState& state);

}  // namespace tentacle::translate
