// tentacle-record as a process on its own domain (82), beside a 1 kHz EMG stand-in
// (tentacle-demo-source): a SIGTERM closes a complete file whose counts are the recorder's own,
// with 0 gaps at the stream's rate; a SIGKILL leaves a file that `--recover` makes complete; a
// full disk (/dev/full) and an unwritable path stop the recorder (exit 1) naming the path while
// the stream runs on; a bad flag exits 2. The whole rig's recording is checked by sim_rig_test.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include "process.h"
#include "recording_check.h"
#include "tentacle/textio/lines.h"

namespace tentacle::testing {
namespace {

const std::string kDomain = "82";
const std::string kEmgRaw = "tentacle/emg/raw";
const std::string kHealth = "tentacle/health";

std::string Folder() {
  const std::string dir = ::testing::TempDir() + "/record_test_" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  return dir;
}

std::string ReadText(const std::string& path) {
  std::string text, error;
  textio::ReadWholeFile(path, &text, &error);  // "" when missing
  return text;
}

std::vector<std::string> RecorderArgs(std::vector<std::string> args) {
  args.insert(args.end(), {"--domain", kDomain, "--transport", "local", "--flush-ms", "200"});
  return args;
}

// The recorder's "recording N topic(s)" line, in its log (stderr), within `timeout`.
bool WaitForLog(const std::string& log, const std::string& text, std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (ReadText(log).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

class RecordTest : public ::testing::Test {
 protected:
  void SetUp() override {
    source_ = std::make_unique<ChildProcess>(
        BinPath("tentacle-demo-source"),
        std::vector<std::string>{"--domain", kDomain, "--transport", "local", "--rate", "1000"},
        std::vector<std::string>{}, dir_ + "/source.log");
  }
  const std::string dir_ = Folder();
  std::unique_ptr<ChildProcess> source_;
};

TEST_F(RecordTest, ASigtermClosesACompleteFileWithTheRecordersCounts) {
  const std::string file = dir_ + "/closed.mcap", log = dir_ + "/closed.log";
  ChildProcess recorder(
      BinPath("tentacle-record"),
      RecorderArgs({"--output", file, "--topics", kEmgRaw + "," + kHealth, "--compression", "none",
                    "--user", "anna", "--metadata", "site=test"}),
      {}, log);
  ASSERT_TRUE(WaitForLog(log, "recording 2 topic(s)", std::chrono::seconds(20))) << ReadText(log);
  std::this_thread::sleep_for(std::chrono::seconds(4));
  ASSERT_TRUE(recorder.Signal(SIGTERM));
  const auto status = recorder.Wait(std::chrono::seconds(20));
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, 0) << ReadText(log);

  const auto facts = ExpectGoodRecording(file, {kEmgRaw, kHealth}, /*closed=*/true);
  // One 1 kHz stream: nothing lost (the rig's ~5 000 samples/s are sim_rig_test's).
  EXPECT_EQ(facts.sequence_gaps, 0u);
  EXPECT_EQ(facts.counts.count("lost") ? facts.counts.at("lost") : "", "0");
  EXPECT_EQ(facts.counts.count("dropped") ? facts.counts.at("dropped") : "", "0");
  EXPECT_EQ(facts.session.count("user") ? facts.session.at("user") : "", "anna");
  EXPECT_EQ(facts.session.count("site") ? facts.session.at("site") : "", "test");
  const std::uint64_t emg = facts.messages.count(kEmgRaw) ? facts.messages.at(kEmgRaw) : 0;
  ASSERT_GT(emg, 2000u);
  const double rate_hz = static_cast<double>(emg - 1) / facts.span_s.at(kEmgRaw);
  EXPECT_NEAR(rate_hz, 1000.0, 50.0) << "the stream's rate, from the recording";
  EXPECT_GE(facts.messages.count(kHealth) ? facts.messages.at(kHealth) : 0, 3u)
      << "health of the source and of the recorder itself, at 1 Hz";
  const std::string total = facts.counts.count("messages") ? facts.counts.at("messages") : "?";
  EXPECT_NE(ReadText(log).find("recorded " + total + " message(s)"), std::string::npos)
      << ReadText(log);
}

TEST_F(RecordTest, AKilledRecordersFileIsRecovered) {
  const std::string file = dir_ + "/killed.mcap", log = dir_ + "/killed.log";
  {
    ChildProcess recorder(BinPath("tentacle-record"), RecorderArgs({"--output", file}), {}, log);
    ASSERT_TRUE(WaitForLog(log, "recording", std::chrono::seconds(20))) << ReadText(log);
    std::this_thread::sleep_for(std::chrono::seconds(3));
    ASSERT_TRUE(recorder.Signal(SIGKILL));
    ASSERT_TRUE(recorder.Wait(std::chrono::seconds(10)).has_value());
  }
  const std::string recover_log = dir_ + "/recover.log";
  ChildProcess recover(BinPath("tentacle-record"), {"--recover", file}, {}, recover_log);
  const auto status = recover.Wait(std::chrono::seconds(60));
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, 0) << ReadText(recover_log);
  const std::string recovered = dir_ + "/killed.recovered.mcap";
  ASSERT_TRUE(std::filesystem::exists(recovered)) << ReadText(recover_log);
  const auto facts = ExpectGoodRecording(recovered, AllTopics(), /*closed=*/false);
  EXPECT_EQ(facts.sequence_gaps, 0u);
  // Killed after ~3 s with a chunk flushed every 200 ms: at most the last 200 ms are gone.
  EXPECT_GT(facts.messages.count(kEmgRaw) ? facts.messages.at(kEmgRaw) : 0, 1500u);
}

TEST_F(RecordTest, AFullDiskOrAnUnwritablePathStopsOnlyTheRecorder) {
  for (const std::string& path : {std::string("/dev/full"), std::string("/proc/no/such.mcap")}) {
    const std::string log = dir_ + "/fail" + std::to_string(path.size()) + ".log";
    ChildProcess recorder(BinPath("tentacle-record"), RecorderArgs({"--output", path}), {}, log);
    const auto status = recorder.Wait(std::chrono::seconds(30));
    ASSERT_TRUE(status.has_value()) << path << ": the recorder did not stop";
    EXPECT_EQ(*status, 1) << ReadText(log);
    EXPECT_NE(ReadText(log).find(path), std::string::npos) << "the error names the path:\n"
                                                           << ReadText(log);
    EXPECT_TRUE(source_->running()) << "the stream stopped with the recorder";
  }
}

TEST_F(RecordTest, ABadFlagExits2NamingIt) {
  const std::string log = dir_ + "/bad.log";
  ChildProcess bad(BinPath("tentacle-record"),
                   RecorderArgs({"--output", dir_ + "/x.mcap", "--topics", "tentacle/nope"}), {},
                   log);
  const auto status = bad.Wait(std::chrono::seconds(30));
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(*status, 2);
  EXPECT_NE(ReadText(log).find("tentacle/nope"), std::string::npos) << ReadText(log);
}

}  // namespace
}  // namespace tentacle::testing
