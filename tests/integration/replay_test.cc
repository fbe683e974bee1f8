// tentacle-replay against live services, on the recorded grasp tests/data/replay_grasp.mcap (made
// by tests/data/make-replay-fixture.sh from a run of the sim rig): (a) its motor state replayed
// into a live tentacle-detection gives the recorded contact's detection time within one bus
// sample (2 ms at 500 Hz); (b) tentacle-monitor sees the replayed streams at the recorded rates,
// and at twice them with --rate 2; (c) bad input exits 1 naming what is wrong (a missing,
// truncated or foreign file, a topic the file lacks, a channel that is not cdr or has another
// schema), a bad flag exits 2, and SIGINT stops a replay cleanly (exit 0, its summary logged).
// Every expected figure is read from the recording itself. Domains 83 and 84 (docs/testing.md).
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <nlohmann/json.hpp>

#include "json_file.h"
#include "monitor_stream.h"
#include "process.h"
#include "tentacle/mcap/reader.h"
#include "tentacle/mcap/writer.h"
#include "tentacle/transport/node.h"

namespace tentacle::testing {
namespace {

using std::chrono::milliseconds;

const std::string kFixture = std::string(TENTACLE_SOURCE_DIR) + "/tests/data/replay_grasp.mcap";
const std::string kMotor = "tentacle/actuation/motor_state";
const std::string kCommand = "tentacle/control/velocity_command";
const std::string kContact = "tentacle/detection/contact";
constexpr std::int64_t kBusPeriodNs = 2000000;  // one sample at the 500 Hz bus

template <class T>
bool Decode(const mcap::MessageView& m, T& sample) {
  typename transport::MsgTraits<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(m.size));
  std::memcpy(payload.data, m.data, m.size);
  payload.length = static_cast<std::uint32_t>(m.size);
  return type.deserialize(&payload, &sample);
}

// What the recording says: the contact's detection time, and each topic's count and rate.
struct Recorded {
  std::int64_t contact_ns = 0;
  std::map<std::string, std::uint64_t> messages;
  std::map<std::string, double> rate_hz;  // messages over the publish-time span
};

Recorded ReadFixture() {
  Recorded r;
  const mcap::Reader reader(kFixture);
  std::map<std::string, std::pair<std::uint64_t, std::uint64_t>> span;
  reader.ForEachMessage([&](const mcap::MessageView& m) {
    const std::string& topic = reader.channels().at(m.channel_id).topic;
    auto& s = span[topic];
    s.first = r.messages[topic] == 0 ? m.publish_time : std::min(s.first, m.publish_time);
    s.second = std::max(s.second, m.publish_time);
    ++r.messages[topic];
    msg::ContactEvent event;
    if (topic == kContact && r.contact_ns == 0 && Decode(m, event) &&
        event.kind() == msg::CONTACT_DETECTED) {
      r.contact_ns = event.detection_time_ns();
    }
    return true;
  });
  for (const auto& [topic, s] : span) {
    if (r.messages[topic] > 1) {
      r.rate_hz[topic] = static_cast<double>(r.messages[topic] - 1) /
                         (static_cast<double>(s.second - s.first) / 1e9);
    }
  }
  return r;
}

std::string FileText(const std::string& path) {
  std::ifstream in(path);
  std::string text;
  for (std::string line; std::getline(in, line);) text += line + "\n";
  return text;
}

struct ReplayRun {
  std::optional<int> status;
  std::vector<std::string> out;
  std::string err;
};

ReplayRun RunReplay(const std::vector<std::string>& args,
                    milliseconds timeout = milliseconds(60000)) {
  static int runs = 0;
  const std::string err_file = ::testing::TempDir() + "/replay_test_" + std::to_string(++runs);
  ChildProcess replay(BinPath("tentacle-replay"), args, {}, err_file);
  ReplayRun run;
  run.status = replay.Wait(timeout);
  if (!run.status) replay.Stop();
  run.out = replay.AllLines();
  run.err = FileText(err_file);
  return run;
}

std::string Joined(const ReplayRun& run) {
  std::string text = run.err;
  for (const auto& line : run.out) text += line + "\n";
  return text;
}

TEST(Replay, FixtureIsAGrasp) {
  const Recorded r = ReadFixture();
  EXPECT_NE(r.contact_ns, 0) << "no contact in " << kFixture;
  EXPECT_GT(r.messages.at(kMotor), 5000u);
  EXPECT_NEAR(r.rate_hz.at(kMotor), 1000.0, 50.0);  // two servos at the 500 Hz bus
}

// (a) The recorded motor state alone (not the recorded contact: detection makes its own).
TEST(Replay, DetectionFindsTheRecordedContact) {
  const Recorded recorded = ReadFixture();
  ASSERT_NE(recorded.contact_ns, 0);
  ChildProcess detection(
      BinPath("tentacle-detection"),
      {"--config", std::string(TENTACLE_SOURCE_DIR) + "/deploy/sim-rig/detection.txtpb", "--domain",
       "83"},
      {}, ::testing::TempDir() + "/replay_test_detection.stderr");
  transport::NodeOptions options;
  options.name = "replay-test";
  options.domain_id = 83;
  options.publish_health = false;
  transport::Node node(options);
  std::mutex mutex;
  std::vector<std::int64_t> detections;
  auto reader = node.CreateReader<msg::ContactEvent>(
      transport::topic::kContact, [&](const msg::ContactEvent& e, const transport::ReceiveInfo&) {
        if (e.kind() != msg::CONTACT_DETECTED) return;
        std::lock_guard<std::mutex> lock(mutex);
        detections.push_back(e.detection_time_ns());
      });

  // The replay waits for detection's reader (however slowly it starts) before the first sample;
  // the contact is transient local, so this reader gets it even if it matches late.
  const ReplayRun run =
      RunReplay({kFixture, "--topics", kMotor, "--domain", "83", "--wait-matched-ms", "20000"});
  ASSERT_EQ(run.status, 0) << Joined(run);
  const std::string summary =
      kMotor + ": " + std::to_string(recorded.messages.at(kMotor)) + " message(s) replayed";
  EXPECT_NE(Joined(run).find(summary), std::string::npos) << Joined(run);
  EXPECT_EQ(Joined(run).find("no reader matched"), std::string::npos) << Joined(run);
  for (int i = 0; i < 40; ++i) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!detections.empty()) break;
    }
    std::this_thread::sleep_for(milliseconds(50));
  }
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(detections.size(), 1u) << "detection's contacts on the replay";
  EXPECT_LE(std::llabs(detections[0] - recorded.contact_ns), kBusPeriodNs)
      << "replayed contact at " << detections[0] << " ns, recorded at " << recorded.contact_ns
      << " ns";
  std::printf("contact: recorded %lld ns, replayed %+lld ns from it\n",
              static_cast<long long>(recorded.contact_ns),
              static_cast<long long>(detections[0] - recorded.contact_ns));
}

// (b) The highest rate the monitor shows for each replayed stream while the replay runs (the
// plateau once its rate window is full of the replay).
std::map<std::string, double> MonitoredRates(MonitorStream& monitor, ChildProcess& replay) {
  std::map<std::string, double> peak;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(40);
  while (std::chrono::steady_clock::now() < deadline) {
    const auto snapshot =
        monitor.WaitFor([](const nlohmann::json&) { return true; }, milliseconds(2000));
    if (snapshot) {
      for (const auto& topic : {kMotor, kCommand}) {
        if (const auto* e = FindEndpoint(*snapshot, "replay", topic, "writer")) {
          peak[topic] = std::max(peak[topic], (*e)["rate_hz"].get<double>());
        }
      }
    }
    if (!replay.running()) break;
  }
  return peak;
}

TEST(Replay, MonitorSeesTheRecordedRates) {
  const Recorded recorded = ReadFixture();
  MonitorStream monitor("84");
  for (const double rate : {1.0, 2.0}) {
    ChildProcess replay(BinPath("tentacle-replay"),
                        {kFixture, "--domain", "84", "--rate", rate == 1.0 ? "1" : "2",
                         "--wait-matched-ms", "0", "--log-level", "warn"},
                        {}, ::testing::TempDir() + "/replay_test_monitor.stderr");
    const auto peak = MonitoredRates(monitor, replay);
    EXPECT_EQ(replay.Wait(milliseconds(20000)), 0);
    for (const auto& topic : {kMotor, kCommand}) {
      const double expected = rate * recorded.rate_hz.at(topic);
      ASSERT_TRUE(peak.count(topic)) << topic << " never shown at --rate " << rate;
      EXPECT_NEAR(peak.at(topic), expected, 0.05 * expected) << topic << " at --rate " << rate;
      std::printf("--rate %.0f: %s recorded %.1f Hz, monitored %.1f Hz\n", rate, topic.c_str(),
                  recorded.rate_hz.at(topic), peak.at(topic));
    }
  }
}

// A recording with one channel of the motor-state topic, as `encoding` with schema `type`.
std::string OneChannel(const std::string& name, const std::string& encoding,
                       const std::string& type) {
  const std::string path = ::testing::TempDir() + "/replay_test_" + name + ".mcap";
  mcap::Writer writer(path);
  const auto schema = writer.AddSchema(type, "omgidl", "module m { struct S { long x; }; };");
  const auto channel = writer.AddChannel(schema, kMotor, encoding, {});
  const std::uint8_t bytes[8] = {0, 1, 0, 0, 1, 0, 0, 0};
  writer.Write(channel, 1, 1000, 1000, bytes, sizeof(bytes));
  writer.Close();
  return path;
}

// (c) Bad input, a bad flag, and a stop.
TEST(Replay, ErrorExitsNameWhatIsWrong) {
  const std::string dir = ::testing::TempDir();
  struct Case {
    std::vector<std::string> args;
    int status;
    std::string message;
  };
  const std::string truncated = dir + "/replay_test_truncated.mcap";
  std::filesystem::copy_file(kFixture, truncated,
                             std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(truncated, std::filesystem::file_size(kFixture) / 2);
  const std::string garbage = dir + "/replay_test_garbage.mcap";
  std::ofstream(garbage) << "not a recording\n";
  const std::vector<Case> cases = {
      {{dir + "/replay_test_missing.mcap"}, 1, "cannot open"},
      {{truncated}, 1, truncated + ": offset"},
      {{garbage}, 1, "not an MCAP file: bad magic at offset 0"},
      {{kFixture, "--topics", "tentacle/emg/raw"},
       1,
       "has no channel of 'tentacle/emg/raw'; it has: " + kMotor + ", " + kCommand + ", " +
           kContact},
      {{OneChannel("json", "json", "tentacle::msg::MotorState")},
       1,
       "channel 1 (" + kMotor + "): message encoding 'json' is not cdr"},
      {{OneChannel("schema", "cdr", "m::S")},
       1,
       "channel 1 (" + kMotor +
           "): schema 'm::S' is not the topic's type "
           "tentacle::msg::MotorState"},
      {{kFixture, "--rate", "1000"}, 2, "--rate"},
      {{kFixture, "--start", "3", "--end", "2"}, 2, "--end"},
      {{kFixture, "--start", "100"}, 1, "--start: 100.000 s is past the end"},
      {{}, 2, "give exactly one FILE"},
  };
  for (const auto& c : cases) {
    std::vector<std::string> args = c.args;
    args.insert(args.end(), {"--domain", "84"});
    const ReplayRun run = RunReplay(args, milliseconds(20000));
    EXPECT_EQ(run.status, c.status) << Joined(run);
    EXPECT_NE(Joined(run).find(c.message), std::string::npos)
        << "expected '" << c.message << "' in:\n"
        << Joined(run);
  }

  // SIGINT in the middle of a slow replay: a clean stop, with the summary.
  ChildProcess slow(BinPath("tentacle-replay"),
                    {kFixture, "--domain", "84", "--rate", "0.1", "--wait-matched-ms", "0"}, {},
                    dir + "/replay_test_sigint.stderr");
  std::this_thread::sleep_for(milliseconds(1500));
  ASSERT_TRUE(slow.Signal(SIGINT));
  EXPECT_EQ(slow.Wait(milliseconds(5000)), 0);
  std::string all = FileText(dir + "/replay_test_sigint.stderr");
  for (const auto& line : slow.AllLines()) all += line + "\n";
  EXPECT_NE(all.find("(stopped)"), std::string::npos) << all;
}

}  // namespace
}  // namespace tentacle::testing
