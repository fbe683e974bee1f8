// Maps every IDL type to its generated PubSubType.
#pragma once

#include "actuationPubSubTypes.h"
#include "calibrationPubSubTypes.h"
#include "controlPubSubTypes.h"
#include "detectionPubSubTypes.h"
#include "emgPubSubTypes.h"
#include "hapticsPubSubTypes.h"
#include "healthPubSubTypes.h"
#include "tentaclePubSubTypes.h"

namespace tentacle::transport {

template <class T>
struct MsgTraits;

#define TENTACLE_MSG_TRAITS(Type)              \
  template <>                                  \
  struct MsgTraits<msg::Type> {                \
    using PubSubType = msg::Type##PubSubType;  \
  }

TENTACLE_MSG_TRAITS(EmgFrame);
TENTACLE_MSG_TRAITS(EmgEnvelope);
TENTACLE_MSG_TRAITS(Activation);
TENTACLE_MSG_TRAITS(VelocityCommand);
TENTACLE_MSG_TRAITS(MotorState);
TENTACLE_MSG_TRAITS(ContactEvent);
TENTACLE_MSG_TRAITS(TentacleState);
TENTACLE_MSG_TRAITS(TactorCommand);
TENTACLE_MSG_TRAITS(TactorState);
TENTACLE_MSG_TRAITS(CalibrationRequest);
TENTACLE_MSG_TRAITS(CalibrationState);
TENTACLE_MSG_TRAITS(Health);

#undef TENTACLE_MSG_TRAITS

}  // namespace tentacle::transport
