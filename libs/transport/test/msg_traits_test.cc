// Unit test of the MsgTraits generated from idl/ (cmake/GenerateMsgTraits.cmake): every struct
// that carries a Header has its PubSubType, and no other struct has traits.
#include <gtest/gtest.h>

#include <string>
#include <type_traits>

#include "tentacle/transport/msg_traits.h"

namespace tentacle::transport {
namespace {

template <class T, class = void>
struct HasTraits : std::false_type {};
template <class T>
struct HasTraits<T, std::void_t<typename MsgTraits<T>::PubSubType>> : std::true_type {};

static_assert(HasTraits<msg::Health>::value);
static_assert(!HasTraits<msg::Header>::value, "the header itself is not a topic type");
static_assert(!HasTraits<msg::EndpointHealth>::value, "a struct nested in Health");
static_assert(!HasTraits<msg::MetricHealth>::value, "a struct nested in Health");

template <class T>
std::string TypeName() {
  return typename MsgTraits<T>::PubSubType().getName();
}

TEST(MsgTraits, EveryTopicTypeMapsToItsPubSubType) {
  EXPECT_EQ(TypeName<msg::EmgFrame>(), "tentacle::msg::EmgFrame");
  EXPECT_EQ(TypeName<msg::EmgEnvelope>(), "tentacle::msg::EmgEnvelope");
  EXPECT_EQ(TypeName<msg::Activation>(), "tentacle::msg::Activation");
  EXPECT_EQ(TypeName<msg::VelocityCommand>(), "tentacle::msg::VelocityCommand");
  EXPECT_EQ(TypeName<msg::MotorState>(), "tentacle::msg::MotorState");
  EXPECT_EQ(TypeName<msg::ContactEvent>(), "tentacle::msg::ContactEvent");
  EXPECT_EQ(TypeName<msg::TentacleState>(), "tentacle::msg::TentacleState");
  EXPECT_EQ(TypeName<msg::TactorCommand>(), "tentacle::msg::TactorCommand");
  EXPECT_EQ(TypeName<msg::TactorState>(), "tentacle::msg::TactorState");
  EXPECT_EQ(TypeName<msg::CalibrationRequest>(), "tentacle::msg::CalibrationRequest");
  EXPECT_EQ(TypeName<msg::CalibrationState>(), "tentacle::msg::CalibrationState");
  EXPECT_EQ(TypeName<msg::Health>(), "tentacle::msg::Health");
}

}  // namespace
}  // namespace tentacle::transport
