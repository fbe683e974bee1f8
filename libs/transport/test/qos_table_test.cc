// Unit tests of the QoS table and its conversion to Fast DDS QoS (no network).
#include <gtest/gtest.h>

#include <set>

#include "tentacle/transport/qos_convert.h"
#include "tentacle/transport/qos_table.h"

namespace tentacle::transport {
namespace {

TEST(QosTable, EveryEntryIsValidAndUnique) {
  std::set<std::string> names;
  for (const auto& qos : QosTable()) {
    EXPECT_EQ(Validate(qos), "") << qos.topic;
    EXPECT_TRUE(names.insert(qos.topic).second) << "duplicate " << qos.topic;
    EXPECT_EQ(qos.topic.rfind("tentacle/", 0), 0u) << qos.topic;
  }
  EXPECT_EQ(names.size(), 12u);
}

TEST(QosTable, StreamsHaveDeadlinesAndManualLiveliness) {
  for (auto name : {topic::kEmgRaw, topic::kEmgEnvelope, topic::kActivation,
                    topic::kVelocityCommand, topic::kMotorState, topic::kTentacleState,
                    topic::kTactorCommand, topic::kTactorState, topic::kHealth}) {
    TopicQos qos = QosFor(name);
    EXPECT_GT(qos.deadline_ms, 0) << name;
    EXPECT_EQ(qos.liveliness, Liveliness::kManualByTopic) << name;
    if (name == topic::kHealth) continue;  // liveliness asserted at 10 Hz, checked below
    EXPECT_GT(qos.lease_ms, qos.deadline_ms) << name;
    // No deadline below what a general-purpose machine keeps (a 1 kHz loop wakes up to 9 ms
    // late, docs/transport.md), and a stall of any stream the loop depends on is seen within
    // actuation's 20 ms safety window; slow streams within five periods.
    EXPECT_GE(qos.deadline_ms, 10.0) << name;
    if (qos.nominal_rate_hz >= 500) {
      EXPECT_LE(qos.deadline_ms, 20.0) << name;
    } else {
      EXPECT_LE(qos.deadline_ms, 5.0 * 1000.0 / qos.nominal_rate_hz) << name;
    }
    // Fast streams buffer 100 ms, so a reader stalled that long loses nothing; the velocity
    // command is acted on newest-first and keeps a short history on purpose.
    if (qos.nominal_rate_hz >= 500 && name != topic::kVelocityCommand) {
      EXPECT_GE(qos.history_depth, qos.nominal_rate_hz / 10.0) << name;
    }
  }
  // A dead process must be seen as gone within a second: the health lease is short and the
  // reporter asserts it several times per lease.
  TopicQos health = QosFor(topic::kHealth);
  EXPECT_LE(health.lease_ms, 1000.0);
  EXPECT_GE(health.liveliness_assert_hz * health.lease_ms / 1000.0, 3.0);
  EXPECT_DOUBLE_EQ(QosFor(topic::kEmgRaw).deadline_ms, 20.0);
  EXPECT_DOUBLE_EQ(QosFor(topic::kVelocityCommand).deadline_ms, 20.0);
}

TEST(QosTable, EventsHaveNoDeadline) {
  for (auto name : {topic::kContact, topic::kCalibrationRequest, topic::kCalibrationState}) {
    TopicQos qos = QosFor(name);
    EXPECT_EQ(qos.deadline_ms, 0) << name;
    EXPECT_EQ(qos.liveliness, Liveliness::kAutomatic) << name;
    EXPECT_EQ(qos.reliability, Reliability::kReliable) << name;
  }
  EXPECT_EQ(QosFor(topic::kCalibrationState).durability, Durability::kTransientLocal);
  EXPECT_EQ(QosFor(topic::kContact).durability, Durability::kTransientLocal);
}

TEST(QosTable, UnknownTopicGetsDefaults) {
  EXPECT_FALSE(IsKnownTopic("lab/my_topic"));
  TopicQos qos = QosFor("lab/my_topic");
  EXPECT_EQ(qos.topic, "lab/my_topic");
  EXPECT_EQ(qos.deadline_ms, 0);
  EXPECT_EQ(qos.history_depth, 10);
  EXPECT_EQ(Validate(qos), "");
}

TEST(QosTable, ValidateNamesTheProblem) {
  TopicQos qos = QosFor(topic::kEmgRaw);
  qos.history_depth = 0;
  EXPECT_NE(Validate(qos).find("history_depth"), std::string::npos);
  qos = QosFor(topic::kEmgRaw);
  qos.lease_ms = 1.0;
  EXPECT_NE(Validate(qos).find("lease"), std::string::npos);
  qos = QosFor(topic::kEmgRaw);
  qos.deadline_ms = 0.5;
  EXPECT_NE(Validate(qos).find("deadline"), std::string::npos);
}

TEST(QosConvert, RoundTripsThroughFastDdsQos) {
  for (const auto& entry : QosTable()) {
    auto writer = ToWriterQos(entry);
    auto reader = ToReaderQos(entry);
    TopicQos from_writer = FromWriterQos(entry.topic, writer, entry);
    TopicQos from_reader = FromReaderQos(entry.topic, reader, entry);
    for (const TopicQos& back : {from_writer, from_reader}) {
      // No native deadline: the transport counts the table's deadline itself.
      EXPECT_EQ(back.deadline_ms, 0.0) << entry.topic;
      EXPECT_EQ(back.reliability, entry.reliability) << entry.topic;
      EXPECT_EQ(back.history_depth, entry.history_depth) << entry.topic;
      EXPECT_EQ(back.durability, entry.durability) << entry.topic;
      EXPECT_EQ(back.liveliness, entry.liveliness) << entry.topic;
      EXPECT_NEAR(back.lease_ms, entry.lease_ms, 1e-6) << entry.topic;
    }
  }
  auto raw = ToWriterQos(QosFor(topic::kEmgRaw));
  EXPECT_TRUE(raw.deadline().period == eprosima::fastrtps::c_TimeInfinite);
  EXPECT_TRUE(ToReaderQos(QosFor(topic::kEmgRaw)).deadline().period ==
              eprosima::fastrtps::c_TimeInfinite);
  EXPECT_EQ(raw.liveliness().kind, eprosima::fastdds::dds::MANUAL_BY_TOPIC_LIVELINESS_QOS);
}

}  // namespace
}  // namespace tentacle::transport
