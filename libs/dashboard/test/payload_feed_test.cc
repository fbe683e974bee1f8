// FeedPayload: a payload serialized by the generated type reaches the model (or the health
// board); a topic the dashboard does not draw and a payload that is not of the type are told
// apart and change nothing.
#include "tentacle/dashboard/payload_feed.h"

#include <gtest/gtest.h>

#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "healthPubSubTypes.h"
#include "tentacle/transport/msg_traits.h"
#include "tentacle/transport/qos_table.h"

namespace tentacle::dashboard {
namespace {

namespace topic = transport::topic;

template <class T>
std::vector<std::uint8_t> Serialize(T& sample) {
  typename transport::MsgTraits<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  EXPECT_TRUE(type.serialize(&sample, &payload));
  return {payload.data, payload.data + payload.length};
}

TEST(FeedPayload, DecodesEachDrawnTopicIntoTheModel) {
  DashboardModel model;
  monitor::HealthBoard board;
  msg::MotorState m;
  m.motor_id(2);
  m.bus_time_ns(1'700'000'000'000'000'000LL);
  m.current_ma(250.0F);
  const auto bytes = Serialize(m);
  EXPECT_EQ(FeedPayload(model, &board, topic::kMotorState, bytes.data(), bytes.size(), 0, 1),
            FeedResult::kFed);
  msg::Health h;
  h.process("sensing");
  h.pid(42);
  h.report_interval_s(1.0F);
  const auto health = Serialize(h);
  EXPECT_EQ(FeedPayload(model, &board, topic::kHealth, health.data(), health.size(), 5, 7),
            FeedResult::kFed);
  const nlohmann::json f = model.TakeFrame(1'700'000'001.0);
  EXPECT_NEAR(f["state"]["motors"]["2"]["current_ma"].get<double>(), 250.0, 1e-3);
  ASSERT_EQ(board.processes().count("sensing"), 1u);
  EXPECT_EQ(board.processes().at("sensing").report.pid, 42);
  EXPECT_EQ(model.counts().at("motor_state"), 1u);
}

TEST(FeedPayload, TellsAnUndrawnTopicFromAPayloadThatIsNotOfTheType) {
  DashboardModel model;
  msg::MotorState m;
  const auto bytes = Serialize(m);
  EXPECT_EQ(FeedPayload(model, nullptr, topic::kTactorCommand, bytes.data(), bytes.size(), 0, 0),
            FeedResult::kNotDrawn);
  const std::vector<std::uint8_t> garbage = {0x00, 0x01, 0x00, 0x00, 0xff};
  EXPECT_EQ(
      FeedPayload(model, nullptr, topic::kTentacleState, garbage.data(), garbage.size(), 0, 0),
      FeedResult::kUndecodable);
  EXPECT_EQ(FeedPayload(model, nullptr, topic::kEmgRaw, garbage.data(), 2, 0, 0),
            FeedResult::kUndecodable);
  EXPECT_TRUE(model.counts().empty());
}

}  // namespace
}  // namespace tentacle::dashboard
