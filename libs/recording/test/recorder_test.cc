// Unit tests of the recorder without DDS: what it writes (one schema per type, one channel per
// topic with its type, the metadata, every sample with its times and bytes, the counts at close)
// read back with tentacle::mcap::Reader; a chunk on disk within the flush period while it runs;
// gaps and drops counted; an unwritable path and a full disk named; the session metadata.
#include "tentacle/recording/recorder.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <thread>

#include "tentacle/mcap/reader.h"
#include "tentacle/mcap/recover.h"
#include "tentacle/recording/session_metadata.h"

namespace tentacle::recording {
namespace {

std::atomic<std::uint64_t> fake_now{1'000'000};
std::uint64_t FakeClock() { return fake_now += 1000; }

std::string TempPath(const std::string& name) {
  return ::testing::TempDir() + "/recorder_test_" + std::to_string(getpid()) + "_" + name;
}

std::vector<RecordedTopic> Topics() {
  return {{"t/a", "pkg::A", "module pkg { struct A { long x; }; };"},
          {"t/b", "pkg::B", "module pkg { struct B { long y; }; };"},
          {"t/a2", "pkg::A", "module pkg { struct A { long x; }; };"}};
}

std::vector<std::uint8_t> Bytes(std::size_t size, int seed) {
  std::vector<std::uint8_t> bytes(size);
  for (std::size_t i = 0; i < size; ++i) bytes[i] = static_cast<std::uint8_t>(seed * 31 + i);
  return bytes;
}

const std::map<std::string, std::string>* FindMetadata(const mcap::Reader& reader,
                                                       const std::string& name) {
  for (const auto& [record, values] : reader.metadata()) {
    if (record == name) return &values;
  }
  return nullptr;
}

TEST(Recorder, WritesSchemasChannelsMetadataAndEverySample) {
  const std::string path = TempPath("all.mcap");
  RecorderOptions options;
  options.output_path = path;
  options.clock = &FakeClock;
  options.metadata = {{"session", {{"user", "sim"}}}};
  {
    Recorder recorder(Topics(), options);
    for (int i = 0; i < 300; ++i) {
      const auto bytes = Bytes(static_cast<std::size_t>(20 + i % 50), i);
      recorder.OnSample(static_cast<std::size_t>(i % 3), static_cast<std::uint64_t>(i + 1),
                        5000 + i, bytes.data(), bytes.size(), i == 10 ? 2 : 0);
    }
    recorder.Close();
    const auto counts = recorder.Counts();
    ASSERT_EQ(counts.size(), 3u);
    EXPECT_EQ(counts[0].written, 100u);
    EXPECT_EQ(counts[1].lost, 2u);  // sample 10 is on t/b
    EXPECT_EQ(counts[0].dropped + counts[1].dropped + counts[2].dropped, 0u);
  }
  mcap::Reader reader(path);
  ASSERT_TRUE(reader.has_summary());
  ASSERT_EQ(reader.schemas().size(), 2u) << "one schema per type";
  for (const auto& [id, schema] : reader.schemas()) {
    EXPECT_EQ(schema.encoding, "omgidl");
    EXPECT_NE(schema.data.find("struct " + schema.name.substr(5)), std::string::npos);
  }
  ASSERT_EQ(reader.channels().size(), 3u);
  std::map<std::uint16_t, std::string> topic_of;
  for (const auto& [id, channel] : reader.channels()) {
    EXPECT_EQ(channel.message_encoding, "cdr");
    const auto& schema = reader.schemas().at(channel.schema_id);
    EXPECT_EQ(channel.metadata.at("type_name"), schema.name);
    EXPECT_EQ(schema.name, channel.topic == "t/b" ? "pkg::B" : "pkg::A");
    topic_of[id] = channel.topic;
  }
  int n = 0;
  std::map<std::string, std::uint64_t> last_log;
  reader.ForEachMessage([&](const mcap::MessageView& m) {
    const std::string& topic = topic_of.at(m.channel_id);
    EXPECT_EQ(topic, Topics()[static_cast<std::size_t>(n % 3)].topic);
    EXPECT_EQ(m.sequence, static_cast<std::uint32_t>(n + 1));
    EXPECT_EQ(m.publish_time, 5000u + static_cast<std::uint64_t>(n));
    EXPECT_GT(m.log_time, last_log[topic]);
    last_log[topic] = m.log_time;
    const auto expected = Bytes(static_cast<std::size_t>(20 + n % 50), n);
    EXPECT_EQ(std::vector<std::uint8_t>(m.data, m.data + m.size), expected);
    ++n;
    return true;
  });
  EXPECT_EQ(n, 300);
  ASSERT_NE(reader.statistics(), nullptr);
  EXPECT_EQ(reader.statistics()->message_count, 300u);
  const auto* session = FindMetadata(reader, "session");
  ASSERT_NE(session, nullptr);
  EXPECT_EQ(session->at("user"), "sim");
  const auto* counts = FindMetadata(reader, "recording");
  ASSERT_NE(counts, nullptr);
  EXPECT_EQ(counts->at("messages"), "300");
  EXPECT_EQ(counts->at("t/b.lost"), "2");
  EXPECT_EQ(counts->at("lost"), "2");
  EXPECT_EQ(counts->at("dropped"), "0");
  std::filesystem::remove(path);
}

TEST(Recorder, FlushesAChunkWithinThePeriodWhileRecording) {
  const std::string path = TempPath("flush.mcap");
  RecorderOptions options;
  options.output_path = path;
  options.flush_period = std::chrono::milliseconds(100);
  Recorder recorder(Topics(), options);
  const auto bytes = Bytes(64, 1);
  for (int i = 0; i < 50; ++i) recorder.OnSample(1, 1, 0, bytes.data(), bytes.size(), 0);
  // Without a Close the file has no summary yet; the flushed chunk is what a SIGKILL leaves.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  std::uint64_t recovered = 0;
  while (std::chrono::steady_clock::now() < deadline && recovered < 50) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::filesystem::copy_file(path, path + ".cut",
                               std::filesystem::copy_options::overwrite_existing);
    try {
      recovered = mcap::Recover(path + ".cut", path + ".recovered").messages;
    } catch (const mcap::McapError&) {
      recovered = 0;
    }
  }
  EXPECT_EQ(recovered, 50u);
  recorder.Close();
  std::filesystem::remove(path);
  std::filesystem::remove(path + ".cut");
  std::filesystem::remove(path + ".recovered");
}

TEST(Recorder, NamesAnUnwritablePath) {
  RecorderOptions options;
  options.output_path = "/nonexistent-folder/x.mcap";
  try {
    Recorder recorder(Topics(), options);
    FAIL() << "an unwritable path was accepted";
  } catch (const mcap::McapError& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent-folder/x.mcap"), std::string::npos)
        << error.what();
  }
}

TEST(Recorder, AFullDiskStopsTheRecordingNamingThePath) {
  RecorderOptions options;
  options.output_path = "/dev/full";
  options.flush_period = std::chrono::milliseconds(20);
  std::unique_ptr<Recorder> recorder;
  try {
    recorder = std::make_unique<Recorder>(Topics(), options);
  } catch (const mcap::McapError& error) {
    // The opening records were flushed at once and did not fit.
    EXPECT_NE(std::string(error.what()).find("/dev/full"), std::string::npos) << error.what();
    return;
  }
  const auto bytes = Bytes(100, 3);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!recorder->failed() && std::chrono::steady_clock::now() < deadline) {
    recorder->OnSample(0, 1, 0, bytes.data(), bytes.size(), 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  ASSERT_TRUE(recorder->failed());
  EXPECT_NE(recorder->error().find("/dev/full"), std::string::npos) << recorder->error();
  recorder->OnSample(0, 1, 0, bytes.data(), bytes.size(), 0);  // still safe to call
  EXPECT_GT(recorder->Counts()[0].dropped, 0u);
  EXPECT_THROW(recorder->Close(), mcap::McapError);
}

TEST(Recorder, CountsDropsWhenTheQueueIsFull) {
  const std::string path = TempPath("drops.mcap");
  RecorderOptions options;
  options.output_path = path;
  options.queue_bytes = 4096;
  Recorder recorder(Topics(), options);
  const auto big = Bytes(3000, 4);
  // Two samples of 3 KB cannot both be in a 4 KiB ring: unless the writer thread takes the
  // first in between, the second is dropped; many in a row must drop some.
  for (int i = 0; i < 2000; ++i) recorder.OnSample(2, 1, 0, big.data(), big.size(), 0);
  recorder.Close();
  const auto c = recorder.Counts()[2];
  EXPECT_EQ(c.received, 2000u);
  EXPECT_GT(c.dropped, 0u);
  EXPECT_EQ(c.written + c.dropped, c.received);
  mcap::Reader reader(path);
  const auto* counts = FindMetadata(reader, "recording");
  ASSERT_NE(counts, nullptr);
  EXPECT_EQ(counts->at("t/a2.dropped"), std::to_string(c.dropped));
  std::filesystem::remove(path);
}

TEST(SessionMetadata, RecordsTheSessionAndEveryConfigWithItsText) {
  const std::string config = TempPath("sensing.txtpb");
  const std::string scenario = TempPath("grasp.txtpb");
  std::ofstream(config) << "channel_count: 2\n";
  std::ofstream(scenario) << "seed: 3\n";
  SessionInputs in;
  in.scenario_path = scenario;
  in.user = "anna";
  in.software_version = "1.2.3";
  in.host = "desk";
  in.start_time_ns = 1'766'015'939'123'000'000;
  in.topics = {"t/a", "t/b"};
  in.compression = "zstd";
  in.extra = {"site=lab 2", "arm=left"};
  in.config_files = {"sensing=" + config};
  const auto records = SessionMetadata(in);
  ASSERT_EQ(records.size(), 3u);
  EXPECT_EQ(records[0].first, "session");
  const auto& s = records[0].second;
  EXPECT_EQ(s.at("user"), "anna");
  EXPECT_EQ(s.at("software_version"), "1.2.3");
  EXPECT_EQ(s.at("scenario"), Stem(scenario));
  EXPECT_EQ(s.at("topics"), "t/a,t/b");
  EXPECT_EQ(s.at("site"), "lab 2");
  EXPECT_EQ(s.at("arm"), "left");
  EXPECT_EQ(s.at("start_time_utc"), "2025-12-17T23:58:59.123Z");
  EXPECT_EQ(records[1].first, "config/scenario");
  EXPECT_EQ(records[1].second.at("text"), "seed: 3\n");
  EXPECT_EQ(records[2].first, "config/sensing");
  EXPECT_EQ(records[2].second.at("path"), config);
  EXPECT_EQ(records[2].second.at("text"), "channel_count: 2\n");
  std::filesystem::remove(config);
  std::filesystem::remove(scenario);
}

TEST(SessionMetadata, NamesWhatIsWrong) {
  SessionInputs in;
  in.extra = {"novalue"};
  EXPECT_THROW(
      {
        try {
          SessionMetadata(in);
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("'novalue'"), std::string::npos);
          throw;
        }
      },
      std::invalid_argument);
  in.extra.clear();
  in.config_files = {"control=/nonexistent/control.txtpb"};
  try {
    SessionMetadata(in);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/control.txtpb"), std::string::npos);
  }
}

TEST(SessionMetadata, SplitsListsAndStems) {
  EXPECT_EQ(SplitList(" a=1, b=2 ,,"), (std::vector<std::string>{"a=1", "b=2"}));
  EXPECT_EQ(Stem("deploy/scenarios/sim_rig_grasp.txtpb"), "sim_rig_grasp");
  EXPECT_EQ(Stem("plain"), "plain");
  EXPECT_EQ(UtcCompact(1'766'015'939'123'000'000), "20251217T235859Z");
}

}  // namespace
}  // namespace tentacle::recording
