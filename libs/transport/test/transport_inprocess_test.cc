// In-process DDS tests of the transport on their own domain (61): header filling, delivery,
// latency and loss figures, deadline accounting, health publication, XML profile handling, and
// the raw endpoints (payloads as received, their health, republication).
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <functional>
#include <mutex>
#include <set>
#include <thread>

#include "emgPubSubTypes.h"
#include "healthPubSubTypes.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/node.h"

namespace tentacle::transport {
namespace {

constexpr int kDomain = 61;

NodeOptions Options(const std::string& name) {
  NodeOptions options;
  options.name = name;
  options.domain_id = kDomain;
  options.transport = "local";
  options.health_period = std::chrono::milliseconds(200);
  return options;
}

const EndpointSnapshot* Find(const std::vector<EndpointSnapshot>& snaps, std::string_view topic,
                             EndpointRole role) {
  for (const auto& snap : snaps) {
    if (snap.topic == topic && snap.role == role) return &snap;
  }
  return nullptr;
}

TEST(Transport, DeliversWithHeaderAndMeasuresLatency) {
  Node pub_node(Options("inproc-pub"));
  Node sub_node(Options("inproc-sub"));
  std::mutex mutex;
  std::vector<msg::EmgFrame> received;
  std::vector<ReceiveInfo> infos;
  auto reader = sub_node.CreateReader<msg::EmgFrame>(
      topic::kEmgRaw, [&](const msg::EmgFrame& frame, const ReceiveInfo& info) {
        std::lock_guard<std::mutex> lock(mutex);
        received.push_back(frame);
        infos.push_back(info);
      });
  auto writer = pub_node.CreateWriter<msg::EmgFrame>(topic::kEmgRaw);
  ASSERT_TRUE(writer->WaitForMatched(1, std::chrono::seconds(10)));
  ASSERT_TRUE(reader->WaitForMatched(1, std::chrono::seconds(10)));

  msg::EmgFrame frame;
  frame.channel_count(1);
  const std::int64_t origin = RealtimeNs() - 5'000'000;  // acquired 5 ms ago
  for (int i = 0; i < 200; ++i) {
    frame.samples_raw()[0] = static_cast<std::uint16_t>(i);
    ASSERT_TRUE(writer->Write(frame, origin));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  for (int i = 0; i < 200; ++i) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (received.size() == 200) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(received.size(), 200u);
  for (std::size_t i = 0; i < received.size(); ++i) {
    EXPECT_EQ(received[i].header().source_id(), "inproc-pub");
    EXPECT_EQ(received[i].header().sequence_number(), i + 1);
    EXPECT_EQ(received[i].header().origin_time_ns(), origin);
    EXPECT_EQ(received[i].samples_raw()[0], i);
    EXPECT_GT(infos[i].latency_us, 0.0);
    EXPECT_LT(infos[i].latency_us, 1e6);
    EXPECT_GE(infos[i].chain_latency_us, 5000.0);
    EXPECT_EQ(infos[i].lost_before, 0u);
  }
  auto snaps = sub_node.Snapshot();
  const EndpointSnapshot* r = Find(snaps, topic::kEmgRaw, EndpointRole::kReader);
  ASSERT_NE(r, nullptr);
  EXPECT_EQ(r->samples_total, 200u);
  EXPECT_EQ(r->samples_lost_total, 0u);
  EXPECT_GT(r->latency_p50_us, 0.0);
  EXPECT_GE(r->latency_p99_us, r->latency_p50_us);
  EXPECT_GE(r->latency_max_us, r->latency_p99_us);
  EXPECT_GE(r->chain_latency_p50_us, 5000.0);
  EXPECT_EQ(r->matched, 1u);
  EXPECT_EQ(r->alive_writers, 1u);
  EXPECT_DOUBLE_EQ(r->deadline_ms, 20.0);
}

TEST(Transport, CountsDeadlineMissesOfAPauseOnBothSides) {
  Node pub_node(Options("inproc-pause-pub"));
  Node sub_node(Options("inproc-pause-sub"));
  std::atomic<int> count{0};
  auto reader = sub_node.CreateReader<msg::EmgFrame>(
      topic::kEmgRaw, [&](const msg::EmgFrame&, const ReceiveInfo&) { ++count; });
  auto writer = pub_node.CreateWriter<msg::EmgFrame>(topic::kEmgRaw);
  ASSERT_TRUE(reader->WaitForMatched(1, std::chrono::seconds(10)));
  ASSERT_TRUE(writer->WaitForMatched(1, std::chrono::seconds(10)));
  msg::EmgFrame frame;
  auto publish_for = [&](int n) {
    auto next = std::chrono::steady_clock::now();
    for (int i = 0; i < n; ++i) {
      writer->Write(frame);
      next += std::chrono::microseconds(1000);
      std::this_thread::sleep_until(next);
    }
  };
  publish_for(50);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the pause
  publish_for(50);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const auto pub_snaps = pub_node.Snapshot();
  const auto sub_snaps = sub_node.Snapshot();
  auto w = Find(pub_snaps, topic::kEmgRaw, EndpointRole::kWriter);
  auto r = Find(sub_snaps, topic::kEmgRaw, EndpointRole::kReader);
  ASSERT_NE(w, nullptr);
  ASSERT_NE(r, nullptr);
  // A 100 ms gap under the table's 20 ms deadline is 5 missed periods; the open gap since the
  // last write (at least 50 ms) adds 2 more until the snapshot. The upper bound allows the
  // sleeps to overrun by 100 ms on a loaded machine.
  ASSERT_DOUBLE_EQ(w->deadline_ms, 20.0);
  EXPECT_GE(w->deadline_missed_total, 6u);
  EXPECT_LE(w->deadline_missed_total, 13u);
  EXPECT_GE(r->deadline_missed_total, 6u);
  EXPECT_LE(r->deadline_missed_total, 13u);
}

TEST(Transport, HealthSamplesCarryEndpointFigures) {
  Node pub_node(Options("inproc-health-pub"));
  Node monitor_node(Options("inproc-health-monitor"));
  std::mutex mutex;
  std::vector<msg::Health> healths;
  EndpointOptions quiet;
  quiet.report_health = false;
  auto health_reader = monitor_node.CreateReader<msg::Health>(
      topic::kHealth,
      [&](const msg::Health& health, const ReceiveInfo&) {
        std::lock_guard<std::mutex> lock(mutex);
        if (health.process() == "inproc-health-pub") healths.push_back(health);
      },
      quiet);
  auto writer = pub_node.CreateWriter<msg::TentacleState>(topic::kTentacleState);
  msg::TentacleState state;
  for (int i = 0; i < 60; ++i) {
    writer->Write(state);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_GE(healths.size(), 3u);
  const msg::Health& last = healths.back();
  EXPECT_EQ(last.pid(), static_cast<int32_t>(getpid()));
  ASSERT_EQ(last.endpoints().size(), 1u);  // the health writer itself is not listed
  EXPECT_EQ(last.endpoints()[0].topic(), std::string(topic::kTentacleState));
  EXPECT_EQ(last.endpoints()[0].role(), msg::ROLE_WRITER);
  EXPECT_NEAR(last.endpoints()[0].rate_hz(), 50.0, 15.0);
  EXPECT_NEAR(last.endpoints()[0].deadline_ms(), 100.0, 1e-3);
}

TEST(Transport, KeyedInstancesAreUnregisteredOnDestruction) {
  Node pub_node(Options("inproc-keyed-pub"));
  Node sub_node(Options("inproc-keyed-sub"));
  std::atomic<int> count{0};
  auto reader = sub_node.CreateReader<msg::MotorState>(
      topic::kMotorState, [&](const msg::MotorState&, const ReceiveInfo&) { ++count; });
  {
    auto writer = pub_node.CreateWriter<msg::MotorState>(topic::kMotorState);
    ASSERT_TRUE(reader->WaitForMatched(1, std::chrono::seconds(10)));
    ASSERT_TRUE(writer->WaitForMatched(1, std::chrono::seconds(10)));
    msg::MotorState state;
    for (int i = 0; i < 40; ++i) {
      state.motor_id(static_cast<std::uint8_t>(1 + i % 2));
      writer->Write(state);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // After a clean shutdown the silent instances must not keep counting deadline misses.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto snaps_before = sub_node.Snapshot();
  auto before = Find(snaps_before, topic::kMotorState, EndpointRole::kReader);
  ASSERT_NE(before, nullptr);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto snaps_after = sub_node.Snapshot();
  auto after = Find(snaps_after, topic::kMotorState, EndpointRole::kReader);
  ASSERT_NE(after, nullptr);
  EXPECT_EQ(count.load(), 40);
  EXPECT_EQ(after->deadline_missed_total, before->deadline_missed_total);
}

TEST(Transport, MalformedProfileIsAStartupError) {
  const std::string path = ::testing::TempDir() + "/malformed_profiles.xml";
  {
    std::ofstream out(path);
    out << "<?xml version=\"1.0\"?><dds><profiles><participant profile_name=\"x\">"
        << "<rtps><builtin></rtps></profiles>";  // unbalanced
  }
  NodeOptions options = Options("inproc-bad-profile");
  options.profiles_file = path;
  try {
    Node node(options);
    FAIL() << "a malformed profile must not be accepted";
  } catch (const TransportError& error) {
    EXPECT_NE(std::string(error.what()).find("malformed"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find(path), std::string::npos) << error.what();
  }
  options.profiles_file = ::testing::TempDir() + "/does_not_exist.xml";
  EXPECT_THROW(Node node(options), TransportError);
}

// Each transport kind that stays on this machine delivers; "udp" is left out because it uses
// every interface and tests talk over loopback only.
class TransportKinds : public ::testing::TestWithParam<std::string> {};

TEST_P(TransportKinds, Delivers) {
  NodeOptions pub_options = Options("inproc-kind-pub");
  pub_options.transport = GetParam();
  NodeOptions sub_options = Options("inproc-kind-sub");
  sub_options.transport = GetParam();
  Node pub_node(pub_options);
  Node sub_node(sub_options);
  EXPECT_EQ(TransportName(pub_node.transport()), GetParam());
  std::atomic<int> count{0};
  auto reader = sub_node.CreateReader<msg::Activation>(
      topic::kActivation, [&](const msg::Activation&, const ReceiveInfo&) { ++count; });
  auto writer = pub_node.CreateWriter<msg::Activation>(topic::kActivation);
  ASSERT_TRUE(reader->WaitForMatched(1, std::chrono::seconds(10)));
  ASSERT_TRUE(writer->WaitForMatched(1, std::chrono::seconds(10)));
  msg::Activation sample;
  for (int i = 0; i < 50; ++i) {
    writer->Write(sample);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  for (int i = 0; i < 200 && count.load() < 50; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(count.load(), 50);
}

INSTANTIATE_TEST_SUITE_P(Local, TransportKinds, ::testing::Values("local", "shm", "loopback"));

TEST(Transport, XmlProfileNamedAfterTopicOverridesTheTable) {
  const std::string path = ::testing::TempDir() + "/override_profiles.xml";
  {
    std::ofstream out(path);
    out << R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <data_writer profile_name="test/override">
      <qos>
        <deadline><period><sec>0</sec><nanosec>7000000</nanosec></period></deadline>
        <reliability><kind>BEST_EFFORT</kind></reliability>
      </qos>
    </data_writer>
    <data_reader profile_name="test/override">
      <qos>
        <deadline><period><sec>0</sec><nanosec>7000000</nanosec></period></deadline>
        <reliability><kind>BEST_EFFORT</kind></reliability>
      </qos>
    </data_reader>
  </profiles>
</dds>
)";
  }
  NodeOptions options = Options("inproc-override");
  options.profiles_file = path;
  Node node(options);
  auto writer = node.CreateWriter<msg::Activation>("test/override");
  auto reader = node.CreateReader<msg::Activation>(
      "test/override", [](const msg::Activation&, const ReceiveInfo&) {});
  EXPECT_DOUBLE_EQ(writer->qos().deadline_ms, 7.0);
  EXPECT_EQ(writer->qos().reliability, Reliability::kBestEffort);
  EXPECT_DOUBLE_EQ(reader->qos().deadline_ms, 7.0);
  // Topics without a profile keep the table's values.
  auto raw = node.CreateWriter<msg::EmgFrame>(topic::kEmgRaw);
  EXPECT_DOUBLE_EQ(raw->qos().deadline_ms, 20.0);
  auto snaps = node.Snapshot();
  auto w = Find(snaps, "test/override", EndpointRole::kWriter);
  ASSERT_NE(w, nullptr);
  EXPECT_DOUBLE_EQ(w->deadline_ms, 7.0);
}

TEST(Transport, ServiceMetricsAreReported) {
  Node node(Options("inproc-metric"));
  LatencyMetric& metric = node.Metric("emg_to_bus");
  EXPECT_EQ(&metric, &node.Metric("emg_to_bus"));
  for (int i = 1; i <= 100; ++i) metric.Record(10.0 * i);
  auto metrics = node.MetricSnapshots();
  ASSERT_EQ(metrics.size(), 1u);
  EXPECT_EQ(metrics[0].name, "emg_to_bus");
  EXPECT_EQ(metrics[0].window_count, 100u);
  EXPECT_DOUBLE_EQ(metrics[0].p50_us, 500.0);
  EXPECT_DOUBLE_EQ(metrics[0].p99_us, 990.0);
  EXPECT_DOUBLE_EQ(metrics[0].max_us, 1000.0);
}

TEST(Transport, TopicTypeMismatchIsAnError) {
  Node node(Options("inproc-mismatch"));
  auto writer = node.CreateWriter<msg::Activation>("test/mismatch");
  EXPECT_THROW(node.CreateWriter<msg::EmgFrame>("test/mismatch"), TransportError);
}

TEST(Transport, BadOptionsAreErrors) {
  NodeOptions options = Options("inproc-bad");
  options.transport = "carrier-pigeon";
  try {
    Node node(options);
    FAIL();
  } catch (const TransportError& error) {
    EXPECT_NE(std::string(error.what()).find("carrier-pigeon"), std::string::npos);
  }
  options = Options("inproc-bad");
  options.domain_id = 500;
  EXPECT_THROW(Node node(options), TransportError);
  options = Options("");
  EXPECT_THROW(Node node(options), TransportError);
}

// Polls `done` (under `mutex`) every 10 ms for up to 10 s.
bool WaitUntilTrue(std::mutex& mutex, const std::function<bool()>& done) {
  for (int i = 0; i < 1000; ++i) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (done()) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(RawEndpoints, HandOverThePayloadAsReceivedWithItsHeaderAndHealth) {
  Node pub_node(Options("raw-pub"));
  Node sub_node(Options("raw-sub"));
  std::mutex mutex;
  std::vector<std::vector<std::uint8_t>> payloads;
  std::vector<std::uint64_t> sequences;
  std::vector<std::uint64_t> lost;
  auto reader = sub_node.CreateRawReader(
      topic::kEmgRaw, [&](const SerializedSample& sample, const ReceiveInfo& info) {
        std::lock_guard<std::mutex> lock(mutex);
        payloads.emplace_back(sample.data, sample.data + sample.size);
        sequences.push_back(sample.header->sequence_number());
        lost.push_back(info.lost_before);
        EXPECT_EQ(sample.header->source_id(), "raw-pub");
      });
  EXPECT_EQ(reader->qos().deadline_ms, QosFor(topic::kEmgRaw).deadline_ms) << "the table's QoS";
  auto writer = pub_node.CreateWriter<msg::EmgFrame>(topic::kEmgRaw);
  ASSERT_TRUE(writer->WaitForMatched(1, std::chrono::seconds(10)));
  ASSERT_TRUE(reader->WaitForMatched(1, std::chrono::seconds(10)));
  msg::EmgFrame frame;
  frame.channel_count(2);
  for (int i = 0; i < 100; ++i) {
    frame.samples_raw()[0] = static_cast<std::uint16_t>(i * 3);
    frame.board_sequence(static_cast<std::uint32_t>(i));
    ASSERT_TRUE(writer->Write(frame));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(WaitUntilTrue(mutex, [&] { return payloads.size() == 100; }));
  std::lock_guard<std::mutex> lock(mutex);
  msg::EmgFramePubSubType type;
  for (std::size_t i = 0; i < payloads.size(); ++i) {
    // RTPS encapsulation first (CDR, either endianness, no options), then the CDR body that the
    // generated type reads back to what was written.
    ASSERT_GE(payloads[i].size(), 4u);
    EXPECT_EQ(payloads[i][0], 0);
    EXPECT_TRUE(payloads[i][1] == 0 || payloads[i][1] == 1);
    eprosima::fastrtps::rtps::SerializedPayload_t payload(
        static_cast<std::uint32_t>(payloads[i].size()));
    std::memcpy(payload.data, payloads[i].data(), payloads[i].size());
    payload.length = static_cast<std::uint32_t>(payloads[i].size());
    msg::EmgFrame back;
    ASSERT_TRUE(type.deserialize(&payload, &back));
    EXPECT_EQ(back.board_sequence(), i);
    EXPECT_EQ(back.samples_raw()[0], i * 3);
    EXPECT_EQ(back.header().sequence_number(), i + 1);
    EXPECT_EQ(sequences[i], i + 1);
    EXPECT_EQ(lost[i], 0u);
  }
  const auto* snap = Find(sub_node.Snapshot(), topic::kEmgRaw, EndpointRole::kReader);
  ASSERT_NE(snap, nullptr) << "the raw reader reports health like a typed one";
  EXPECT_EQ(snap->samples_total, 100u);
  EXPECT_EQ(snap->samples_lost_total, 0u);
  EXPECT_GT(snap->latency_p50_us, 0.0);
}

TEST(RawEndpoints, ReadATypeTheSameNodeAlsoWrites) {
  // The recorder publishes its own health and records everyone's: one type support serves the
  // typed writer and the raw reader of tentacle::msg::Health.
  Node node(Options("raw-self"));
  std::mutex mutex;
  std::set<std::string> processes;
  auto reader = node.CreateRawReader(topic::kHealth, [&](const SerializedSample& sample,
                                                         const ReceiveInfo&) {
    msg::HealthPubSubType type;
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(sample.size));
    std::memcpy(payload.data, sample.data, sample.size);
    payload.length = static_cast<std::uint32_t>(sample.size);
    msg::Health health;
    ASSERT_TRUE(type.deserialize(&payload, &health));
    std::lock_guard<std::mutex> lock(mutex);
    processes.insert(health.process().to_string());
  });
  Node other(Options("raw-other"));
  EXPECT_TRUE(WaitUntilTrue(mutex, [&] { return processes.count("raw-self") == 1; }));
  EXPECT_TRUE(WaitUntilTrue(mutex, [&] { return processes.count("raw-other") == 1; }));
}

TEST(RawEndpoints, RepublishRecordedBytesWithTheirOwnHeader) {
  Node replay_node(Options("raw-replay"));
  Node sub_node(Options("raw-typed-sub"));
  std::mutex mutex;
  std::vector<msg::MotorState> received;
  auto reader = sub_node.CreateReader<msg::MotorState>(
      topic::kMotorState, [&](const msg::MotorState& state, const ReceiveInfo&) {
        std::lock_guard<std::mutex> lock(mutex);
        received.push_back(state);
      });
  auto writer = replay_node.CreateRawWriter(topic::kMotorState);
  EXPECT_EQ(writer->qos().history_depth, QosFor(topic::kMotorState).history_depth);
  ASSERT_TRUE(writer->WaitForMatched(1, std::chrono::seconds(10)));
  ASSERT_TRUE(reader->WaitForMatched(1, std::chrono::seconds(10)));

  // "Recorded" bytes: a sample of another process, serialized by the generated type.
  msg::MotorStatePubSubType type;
  msg::MotorState recorded;
  recorded.motor_id(2);
  recorded.current_ma(123.5F);
  recorded.header().source_id("actuation");
  recorded.header().sequence_number(777);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  ASSERT_TRUE(type.serialize(&recorded, &payload));
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE(writer->Write(payload.data, payload.length, 42));
  }
  const std::uint8_t garbage[8] = {0, 1, 0, 0, 0xff, 0xff, 0xff, 0xff};
  EXPECT_FALSE(writer->Write(garbage, 2)) << "shorter than an encapsulation header";
  EXPECT_FALSE(writer->Write(garbage, sizeof(garbage))) << "no MotorState in 8 bytes";
  ASSERT_TRUE(WaitUntilTrue(mutex, [&] { return received.size() == 20; }));
  std::lock_guard<std::mutex> lock(mutex);
  for (std::size_t i = 0; i < received.size(); ++i) {
    EXPECT_EQ(received[i].motor_id(), 2);
    EXPECT_FLOAT_EQ(received[i].current_ma(), 123.5F);
    EXPECT_EQ(received[i].header().source_id(), "raw-replay");
    EXPECT_EQ(received[i].header().sequence_number(), i + 1);
    EXPECT_EQ(received[i].header().origin_time_ns(), 42);
  }
}

TEST(RawEndpoints, AnUnknownTopicIsAnError) {
  Node node(Options("raw-unknown"));
  EXPECT_THROW(
      node.CreateRawReader("tentacle/nope", [](const SerializedSample&, const ReceiveInfo&) {}),
      TransportError);
  EXPECT_THROW(node.CreateRawWriter("tentacle/nope"), TransportError);
}

}  // namespace
}  // namespace tentacle::transport
