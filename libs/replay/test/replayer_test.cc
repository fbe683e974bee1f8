// libs/replay on recordings written here with tentacle::mcap::Writer from samples serialized by
// the generated PubSubTypes: the plan and each of its errors, the recorded origin time read where
// the type puts it, the
// publish-time order across channels whose log times trail differently, the pacing at several
// rates on a fake clock, --start/--end, invalid payloads, a stop, and no allocation per message.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "alloc_counter.h"
#include "tentacle/mcap/writer.h"
#include "tentacle/msg/topic_catalog.h"
#include "tentacle/replay/replayer.h"
#include "tentacle/transport/msg_traits.h"

namespace tentacle::replay {
namespace {

constexpr std::int64_t kT0 = 1765000000000000000;  // the recording's first publish time, ns
constexpr std::int64_t kMs = 1000000;
const std::string kMotor = "tentacle/actuation/motor_state";
const std::string kCommand = "tentacle/control/velocity_command";

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/replayer_test_" + name;
}

template <class T>
std::vector<std::uint8_t> Serialized(T& sample, std::uint64_t sequence, std::int64_t t_ns) {
  sample.header().source_id("actuation");
  sample.header().sequence_number(sequence);
  sample.header().source_time_ns(t_ns);
  sample.header().origin_time_ns(t_ns - 3 * kMs);
  typename transport::MsgTraits<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  type.serialize(&sample, &payload);
  return {payload.data, payload.data + payload.length};
}

std::string_view CatalogIdl(const std::string& topic) {
  for (const auto& e : msg::kTopicCatalog) {
    if (e.topic == topic) return e.idl;
  }
  return {};
}

// A recording laid out as tentacle-record's: one cdr channel per topic, omgidl schemas.
class Recording {
 public:
  explicit Recording(const std::string& name, std::size_t chunk_size = 4096)
      : path_(TempPath(name)), writer_(path_, Options(chunk_size)) {}

  std::uint16_t Channel(const std::string& topic, const std::string& type,
                        const std::string& encoding = "cdr") {
    const std::uint16_t schema = writer_.AddSchema(type, "omgidl", CatalogIdl(topic));
    return writer_.AddChannel(schema, topic, encoding, {});
  }
  void Write(std::uint16_t channel, const std::vector<std::uint8_t>& payload,
             std::int64_t publish_ns, std::int64_t log_ns) {
    writer_.Write(channel, 0, static_cast<std::uint64_t>(log_ns),
                  static_cast<std::uint64_t>(publish_ns), payload.data(), payload.size());
  }
  const std::string& Close() {
    writer_.Close();
    return path_;
  }

 private:
  static mcap::WriterOptions Options(std::size_t chunk_size) {
    mcap::WriterOptions o;
    o.chunk_size = chunk_size;
    return o;
  }
  std::string path_;
  mcap::Writer writer_;
};

// Motor states every 2 ms (log 4 ms later) and commands every 1 ms (log 1 ms later) for
// `duration_ms`, written in log-time order as the recorder writes them.
std::string TwoStreams(const std::string& name, int duration_ms) {
  Recording r(name);
  const auto motor = r.Channel(kMotor, "tentacle::msg::MotorState");
  const auto command = r.Channel(kCommand, "tentacle::msg::VelocityCommand");
  struct Item {
    std::int64_t log, publish;
    bool is_motor;
    std::uint64_t sequence;
  };
  std::vector<Item> items;
  for (int i = 0; i < duration_ms / 2; ++i) {
    items.push_back({kT0 + 2 * i * kMs + 4 * kMs, kT0 + 2 * i * kMs, true, i + 1u});
  }
  for (int i = 0; i < duration_ms; ++i) {
    items.push_back({kT0 + i * kMs + kMs, kT0 + i * kMs, false, i + 1u});
  }
  std::stable_sort(items.begin(), items.end(),
                   [](const Item& a, const Item& b) { return a.log < b.log; });
  msg::MotorState state;
  msg::VelocityCommand cmd;
  for (const auto& it : items) {
    if (it.is_motor) {
      state.motor_id(1);
      state.bus_time_ns(it.publish - 500000);
      r.Write(motor, Serialized(state, it.sequence, it.publish), it.publish, it.log);
    } else {
      r.Write(command, Serialized(cmd, it.sequence, it.publish), it.publish, it.log);
    }
  }
  return r.Close();
}

// A clock that jumps to each due time; it can ask to stop at the n-th sleep.
class FakeClock : public Clock {
 public:
  std::int64_t NowNs() override { return now_; }
  bool SleepUntilNs(std::int64_t t) override {
    if (++sleeps_ == stop_at_) return false;
    now_ = std::max(now_, t) + lag_ns;
    return true;
  }
  std::int64_t now_ = 5 * kMs;
  int sleeps_ = 0, stop_at_ = -1;
  std::int64_t lag_ns = 0;
};

struct Published {
  std::size_t topic;
  std::int64_t publish_ns, origin_ns, wall_ns;
};

// The header of a payload of the two streams' types, deserialized by the generated type.
template <class T>
msg::Header HeaderOf(const std::uint8_t* data, std::size_t size) {
  typename transport::MsgTraits<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  T sample;
  EXPECT_TRUE(type.deserialize(&payload, &sample));
  return sample.header();
}

// Keeps what it is given; topic 0 must be the motor state, 1 the command (their channel order).
class RecordingSink : public Sink {
 public:
  explicit RecordingSink(Clock& clock) : clock_(clock) { out.reserve(100000); }
  bool Publish(std::size_t topic, const std::uint8_t* data, std::size_t size,
               std::int64_t origin_ns) override {
    const msg::Header h = topic == 0 ? HeaderOf<msg::MotorState>(data, size)
                                     : HeaderOf<msg::VelocityCommand>(data, size);
    out.push_back({topic, h.source_time_ns(), origin_ns, clock_.NowNs()});
    return true;
  }
  std::vector<Published> out;

 private:
  Clock& clock_;
};

// Replays `path` into a RecordingSink on `clock`.
struct Replayed {
  ReplayStats stats;
  std::vector<Published> out;
};
Replayed ReplayFile(const std::string& path, const ReplayOptions& options = {},
                    FakeClock clock = {}) {
  const mcap::Reader reader(path);
  const Replayer replayer(reader, path, options);
  RecordingSink sink(clock);
  Replayed r;
  r.stats = replayer.Run(sink, clock);
  r.out = std::move(sink.out);
  return r;
}

TEST(ReplayOptions, BadOptionsNameTheFlag) {
  ReplayOptions o;
  EXPECT_EQ(Validate(o), "");
  o.rate = 0.001;
  EXPECT_NE(Validate(o).find("--rate"), std::string::npos);
  o.rate = 101;
  EXPECT_NE(Validate(o).find("--rate"), std::string::npos);
  o.rate = 100;
  EXPECT_EQ(Validate(o), "");
  o.start_s = -1;
  EXPECT_NE(Validate(o).find("--start"), std::string::npos);
  o.start_s = 2;
  o.end_s = 2;
  EXPECT_NE(Validate(o).find("--end"), std::string::npos);
  o.end_s = 2.5;
  EXPECT_EQ(Validate(o), "");
}

std::string ErrorOf(const std::string& path, ReplayOptions options) {
  try {
    const mcap::Reader reader(path);
    Replayer replayer(reader, path, std::move(options));
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(Plan, EveryKnownTopicByDefaultAndNewerOnesSkipped) {
  Recording r("plan.mcap");
  const auto motor = r.Channel(kMotor, "tentacle::msg::MotorState");
  const auto future = r.Channel("tentacle/future/thing", "tentacle::msg::Thing");
  msg::MotorState s;
  r.Write(motor, Serialized(s, 1, kT0), kT0, kT0 + kMs);
  r.Write(future, {0, 1, 0, 0}, kT0, kT0 + kMs);
  const std::string path = r.Close();
  const mcap::Reader reader(path);
  const Replayer replayer(reader, path, {});
  ASSERT_EQ(replayer.topics().size(), 1u);
  EXPECT_EQ(replayer.topics()[0].topic, kMotor);
  EXPECT_EQ(replayer.topics()[0].type_name, "tentacle::msg::MotorState");
  ASSERT_EQ(replayer.warnings().size(), 1u);
  EXPECT_NE(
      replayer.warnings()[0].find("channel 2 (tentacle/future/thing): not a topic this build"),
      std::string::npos);
  EXPECT_EQ(replayer.file_start_ns(), kT0);

  ReplayOptions lacks;
  lacks.topics = {kCommand};
  EXPECT_EQ(ErrorOf(path, lacks), "--topics: " + path + " has no channel of '" + kCommand +
                                      "'; it has: " + kMotor + ", tentacle/future/thing");
  ReplayOptions unknown;
  unknown.topics = {"tentacle/future/thing"};
  EXPECT_NE(ErrorOf(path, unknown).find("is not a topic this build knows"), std::string::npos);
}

// A recording of one message on one channel.
std::string OneMessage(const std::string& name, const std::string& topic, const std::string& type,
                       const std::string& encoding = "cdr") {
  Recording r(name);
  r.Write(r.Channel(topic, type, encoding), {1}, kT0, kT0);
  return r.Close();
}

TEST(Plan, ChannelsThatCannotBeReplayedAreNamed) {
  const std::string json = OneMessage("json.mcap", kMotor, "tentacle::msg::MotorState", "json");
  EXPECT_EQ(ErrorOf(json, {}), json + ": channel 1 (" + kMotor +
                                   "): message encoding 'json' is not cdr (the serialized samples "
                                   "DDS carries)");
  const std::string schema = OneMessage("schema.mcap", kMotor, "tentacle::msg::EmgFrame");
  EXPECT_EQ(ErrorOf(schema, {}), schema + ": channel 1 (" + kMotor +
                                     "): schema 'tentacle::msg::EmgFrame' is not the topic's type "
                                     "tentacle::msg::MotorState");
  const std::string none = OneMessage("none.mcap", "other/topic", "x::Y");
  EXPECT_EQ(ErrorOf(none, {}),
            none + ": no channel of a Tentacle topic to replay; it has: other/topic");
  const std::string path = TwoStreams("past.mcap", 1000);
  ReplayOptions late;
  late.start_s = 5;
  EXPECT_EQ(ErrorOf(path, late),
            "--start: 5.000 s is past the end of " + path + " (its messages span 1.002 s)");
  ReplayOptions bad_rate;
  bad_rate.rate = 0;
  EXPECT_NE(ErrorOf(path, bad_rate).find("--rate"), std::string::npos);
}

TEST(Run, PublishTimeOrderAcrossChannels) {
  const std::string path = TwoStreams("order.mcap", 2000);
  const auto [stats, out] = ReplayFile(path);
  ASSERT_EQ(out.size(), 3000u);
  for (std::size_t i = 1; i < out.size(); ++i) {
    ASSERT_LE(out[i - 1].publish_ns, out[i].publish_ns) << i;
  }
  EXPECT_EQ(stats.out_of_window, 0u);
  EXPECT_EQ(stats.messages, 3000u);
  ASSERT_EQ(stats.per_topic.size(), 2u);
  EXPECT_EQ(stats.per_topic[0].published, 1000u);  // motor state, the first channel
  EXPECT_EQ(stats.per_topic[1].published, 2000u);
  EXPECT_EQ(stats.first_publish_ns, kT0);
  EXPECT_EQ(stats.last_publish_ns, kT0 + 1999 * kMs);
  // The origin time as recorded, for the chain latency.
  for (const auto& p : out) ASSERT_EQ(p.origin_ns, p.publish_ns - 3 * kMs);
  // 2 s of the rig's two streams need far less than the bound.
  EXPECT_LT(stats.peak_buffered_bytes, 200000u);
  EXPECT_GT(stats.peak_buffered_bytes, 0u);
}

TEST(Run, PacedOnPublishTimeAtTheRate) {
  const std::string path = TwoStreams("pace.mcap", 1000);
  const mcap::Reader reader(path);
  for (const double rate : {1.0, 2.0, 0.5, 100.0}) {
    ReplayOptions o;
    o.rate = rate;
    const Replayer replayer(reader, path, o);
    FakeClock clock;
    RecordingSink sink(clock);
    const ReplayStats stats = replayer.Run(sink, clock);
    ASSERT_EQ(sink.out.size(), 1500u);
    const std::int64_t wall0 = sink.out[0].wall_ns;
    EXPECT_EQ(wall0, 5 * kMs);
    for (const auto& p : sink.out) {
      const auto due = wall0 + static_cast<std::int64_t>(
                                   std::llround(static_cast<double>(p.publish_ns - kT0) / rate));
      ASSERT_EQ(p.wall_ns, due) << rate;
    }
    EXPECT_EQ(stats.wall_ns, static_cast<std::int64_t>(std::llround(999 * kMs / rate)));
    EXPECT_EQ(stats.max_late_ns, 0);
  }
}

TEST(Run, LatenessIsMeasured) {
  const std::string path = TwoStreams("late.mcap", 100);
  const mcap::Reader reader(path);
  const Replayer replayer(reader, path, {});
  FakeClock clock;
  clock.lag_ns = 300000;  // each wake-up 0.3 ms late, and they add up on the 1 ms grid
  RecordingSink sink(clock);
  const ReplayStats stats = replayer.Run(sink, clock);
  EXPECT_GE(stats.max_late_ns, 300000);
  EXPECT_EQ(stats.messages, 150u);
}

TEST(Run, StartAndEndSelectOnPublishTime) {
  const std::string path = TwoStreams("window.mcap", 4000);
  const mcap::Reader reader(path);
  ReplayOptions o;
  o.start_s = 1.5;
  o.end_s = 2.5;
  const Replayer replayer(reader, path, o);
  FakeClock clock;
  RecordingSink sink(clock);
  const ReplayStats stats = replayer.Run(sink, clock);
  // [1.5, 2.5) s: 500 motor states and 1000 commands.
  ASSERT_EQ(sink.out.size(), 1500u);
  EXPECT_EQ(sink.out.front().publish_ns, kT0 + 1500 * kMs);
  EXPECT_EQ(sink.out.back().publish_ns, kT0 + 2499 * kMs);
  EXPECT_EQ(stats.per_topic[0].published, 500u);
  EXPECT_EQ(sink.out.front().wall_ns, 5 * kMs);  // paced from the first replayed message

  ReplayOptions only;
  only.topics = {kMotor};
  only.start_s = 3.9;
  const Replayer motor(reader, path, only);
  FakeClock clock2;
  RecordingSink sink2(clock2);
  motor.Run(sink2, clock2);
  ASSERT_EQ(sink2.out.size(), 50u);
  for (const auto& p : sink2.out) EXPECT_EQ(p.topic, 0u);
}

TEST(Run, OutOfWindowIsPublishedAndCounted) {
  Recording r("window_exceeded.mcap");
  const auto c = r.Channel(kMotor, "tentacle::msg::MotorState");
  msg::MotorState s;
  for (int i = 0; i < 300; ++i) {
    r.Write(c, Serialized(s, i + 1u, kT0 + i * 10 * kMs), kT0 + i * 10 * kMs, kT0 + i * 10 * kMs);
    // Logged 2 s after it was published: beyond the 1 s window.
    if (i == 200) r.Write(c, Serialized(s, 301, kT0 + 5 * kMs), kT0 + 5 * kMs, kT0 + 2005 * kMs);
  }
  const std::string path = r.Close();
  const auto [stats, out] = ReplayFile(path);
  EXPECT_EQ(stats.out_of_window, 1u);
  EXPECT_EQ(stats.per_topic[0].published, 301u);
  EXPECT_EQ(stats.last_publish_ns, kT0 + 2990 * kMs);
}

TEST(Run, InvalidPayloadsAreCountedNotPublished) {
  Recording r("invalid.mcap");
  const auto c = r.Channel(kMotor, "tentacle::msg::MotorState");
  msg::MotorState s;
  r.Write(c, Serialized(s, 1, kT0), kT0, kT0);
  r.Write(c, {0, 1, 0, 0, 9, 9}, kT0 + kMs, kT0 + kMs);  // CDR_LE, then garbage
  r.Write(c, Serialized(s, 2, kT0 + 2 * kMs), kT0 + 2 * kMs, kT0 + 2 * kMs);
  const std::string path = r.Close();
  const auto [stats, out] = ReplayFile(path);
  EXPECT_EQ(out.size(), 2u);
  EXPECT_EQ(stats.per_topic[0].published, 2u);
  EXPECT_EQ(stats.per_topic[0].invalid, 1u);
}

TEST(Run, StopsWhenTheClockSaysSo) {
  const std::string path = TwoStreams("stop.mcap", 1000);
  const mcap::Reader reader(path);
  const Replayer replayer(reader, path, {});
  FakeClock clock;
  clock.stop_at_ = 11;
  RecordingSink sink(clock);
  const ReplayStats stats = replayer.Run(sink, clock);
  EXPECT_TRUE(stats.stopped);
  EXPECT_EQ(sink.out.size(), 10u);
}

// Once the reorder buffer has its size, messages go through without allocating: a Run over 8 s
// of the two streams allocates no more than one over 4 s (12 000 messages more).
class NullSink : public Sink {
 public:
  bool Publish(std::size_t, const std::uint8_t*, std::size_t, std::int64_t) override {
    ++calls;
    return true;
  }
  std::size_t calls = 0;
};

std::size_t AllocationsOfARun(const std::string& path, std::size_t expected_messages) {
  const mcap::Reader reader(path);
  const Replayer replayer(reader, path, {});
  FakeClock clock;
  NullSink sink;
  testing::AllocationCounter counter;
  replayer.Run(sink, clock);
  const std::size_t allocations = counter.count();
  EXPECT_EQ(sink.calls, expected_messages);
  return allocations;
}

TEST(Run, NoAllocationPerMessage) {
  ASSERT_GT(testing::AllocationsOfAProbe(), 0u) << "the counter is not linked in";
  const std::size_t short_run = AllocationsOfARun(TwoStreams("alloc4.mcap", 4000), 6000);
  const std::size_t long_run = AllocationsOfARun(TwoStreams("alloc8.mcap", 8000), 12000);
  EXPECT_GT(short_run, 0u);  // the buffer, the decoders
  EXPECT_EQ(long_run, short_run);
}

}  // namespace
}  // namespace tentacle::replay
