// tentacle-session's edge: the rig's IDL types to libs/session's plain samples (through the
// topics' translators in libs/translate), and the calibration requests the session sends.
#pragma once

#include <string>

#include "actuationPubSubTypes.h"
#include "calibrationPubSubTypes.h"
#include "controlPubSubTypes.h"
#include "detectionPubSubTypes.h"
#include "hapticsPubSubTypes.h"
#include "tentacle/session/session_plan.h"
#include "tentacle/session/session_recorder.h"

namespace tentacle::session {

ActivationSample FromMsg(const msg::Activation& a);
MotorSample FromMsg(const msg::MotorState& m);
ContactSample FromMsg(const msg::ContactEvent& c);
TactorSample FromMsg(const msg::TactorState& s);
CalibrationSample FromMsg(const msg::CalibrationState& s);

/// START of an MVC calibration of `user` as `step` plans it.
msg::CalibrationRequest StartRequest(const CalibrationStep& step, const std::string& user);
/// LOAD of `user`'s stored profiles.
msg::CalibrationRequest LoadRequest(const std::string& user);

}  // namespace tentacle::session
