// Unit test of the MsgTraits and the topic catalog generated from idl/
// (cmake/GenerateMsgTraits.cmake): every struct that carries a Header has its PubSubType and its
// type objects, no other struct has traits; every topic of the QoS table is in the catalog with
// its type and a schema that defines the type with its includes resolved, and no other topic.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <tuple>
#include <type_traits>

#include <fastrtps/types/TypeObjectFactory.h>

#include "tentacle/msg/topic_catalog.h"
#include "tentacle/transport/node.h"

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

TEST(TopicCatalog, HoldsEveryTopicOfTheQosTableAndNoOther) {
  std::set<std::string> catalog;
  for (const auto& entry : msg::kTopicCatalog) {
    EXPECT_TRUE(catalog.insert(std::string(entry.topic)).second) << entry.topic << " twice";
    EXPECT_TRUE(IsKnownTopic(entry.topic)) << entry.topic << " has no QoS in the table";
  }
  for (const auto& qos : QosTable()) EXPECT_EQ(catalog.count(qos.topic), 1u) << qos.topic;
}

TEST(TopicCatalog, NamesTheTypesTheServicesUse) {
  auto type_of = [](std::string_view topic) {
    for (const auto& entry : msg::kTopicCatalog) {
      if (entry.topic == topic) return std::string(entry.type_name);
    }
    return std::string("(none)");
  };
  EXPECT_EQ(type_of(topic::kEmgRaw), TypeName<msg::EmgFrame>());
  EXPECT_EQ(type_of(topic::kEmgEnvelope), TypeName<msg::EmgEnvelope>());
  EXPECT_EQ(type_of(topic::kActivation), TypeName<msg::Activation>());
  EXPECT_EQ(type_of(topic::kVelocityCommand), TypeName<msg::VelocityCommand>());
  EXPECT_EQ(type_of(topic::kMotorState), TypeName<msg::MotorState>());
  EXPECT_EQ(type_of(topic::kContact), TypeName<msg::ContactEvent>());
  EXPECT_EQ(type_of(topic::kTentacleState), TypeName<msg::TentacleState>());
  EXPECT_EQ(type_of(topic::kTactorCommand), TypeName<msg::TactorCommand>());
  EXPECT_EQ(type_of(topic::kTactorState), TypeName<msg::TactorState>());
  EXPECT_EQ(type_of(topic::kCalibrationRequest), TypeName<msg::CalibrationRequest>());
  EXPECT_EQ(type_of(topic::kCalibrationState), TypeName<msg::CalibrationState>());
  EXPECT_EQ(type_of(topic::kHealth), TypeName<msg::Health>());
}

std::size_t Count(std::string_view text, std::string_view what) {
  std::size_t n = 0;
  for (auto pos = text.find(what); pos != std::string_view::npos; pos = text.find(what, pos + 1)) {
    ++n;
  }
  return n;
}

TEST(TopicCatalog, SchemasDefineTheirTypeWithTheHeaderInlinedOnce) {
  for (const auto& entry : msg::kTopicCatalog) {
    const std::string_view name = entry.type_name.substr(entry.type_name.rfind(':') + 1);
    EXPECT_EQ(entry.type_name.rfind("tentacle::msg::", 0), 0u) << entry.type_name;
    EXPECT_EQ(Count(entry.idl, "struct " + std::string(name) + " {"), 1u) << entry.topic;
    EXPECT_EQ(Count(entry.idl, "struct Header {"), 1u) << entry.topic;
    EXPECT_EQ(Count(entry.idl, "#include"), 0u) << entry.topic;
    EXPECT_LT(entry.idl.find("struct Header {"), entry.idl.find("struct " + std::string(name)))
        << entry.topic << ": the header is defined before its use";
  }
}

template <class... T>
void ExpectTypeObjects(const std::tuple<T...>*) {
  auto* factory = eprosima::fastrtps::types::TypeObjectFactory::get_instance();
  (
      [&] {
        delete static_cast<typename MsgTraits<T>::PubSubType*>(detail::NewTypeSupport<T>());
        const std::string name = TypeName<T>();
        EXPECT_NE(factory->get_type_identifier(name, true), nullptr) << name;
        EXPECT_NE(factory->get_type_object(name, true), nullptr) << name;
      }(),
      ...);
}

TEST(MsgTraits, RegistersTheTypeObjectsOfEveryTopicType) {
  ExpectTypeObjects(static_cast<const TopicTypes*>(nullptr));
  static_assert(std::tuple_size_v<TopicTypes> == 12);
}

}  // namespace
}  // namespace tentacle::transport
