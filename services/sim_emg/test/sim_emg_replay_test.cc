// tentacle-sim-emg as a process, read through the real host reader: exact replay of a small
// recording (and looping a CSV on two channels), and a simulator that is stopped, killed or
// ends: silence and disappearance are reported, nothing hangs. The synthetic stream is in
// sim_emg_test.cc. Every wait has a hard timeout; ChildProcess ends every process.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim_emg_test_util.h"
#include "tentacle/board/board_reader.h"
#include "tentacle/board/frame.h"
#include "tentacle/board/random.h"

namespace tentacle::board::sim_emg_test {
namespace {

using namespace std::chrono_literals;

TEST(SimEmg, ReplayStreamsExactlyTheRecordingThenTheBoardDisappears) {
  Rng rng(3);
  std::vector<std::uint16_t> samples(700);
  for (auto& s : samples) s = static_cast<std::uint16_t>(rng.NextU64() % 4096);
  samples[10] = 4095;  // a rail sample, flagged as clipped
  std::string text =
      "# Simple Text Format\n# Sampling Rate (Hz):= 1000.00\n# Resolution:= 12\n"
      "# Labels:= EMG\n";
  for (auto s : samples) text += std::to_string(s) + "\n";
  const std::string path = WriteFile("replay.txt", text);
  Sim sim = StartSim("replay", {"--replay", path, "--start-delay", "0.5"});
  ASSERT_FALSE(sim.start.is_null());
  EXPECT_EQ(sim.start["mode"], "replay");
  EXPECT_EQ(sim.start["frames"], 700);
  EXPECT_EQ(sim.start["adc_bits"], 12);

  BoardReaderOptions options;
  options.silence_timeout = 3s;  // the simulator waits for us to drain, then leaves
  BoardReader reader(sim.start["link"].get<std::string>(), options);
  std::vector<Frame> frames;
  std::optional<BoardError> error;
  const auto give_up = Clock::now() + 10s;
  Frame frame;
  while (Clock::now() < give_up) {
    try {
      if (reader.Read(frame, 50ms)) frames.push_back(frame);
    } catch (const BoardError& e) {
      error = e;
      break;
    }
  }
  ASSERT_EQ(frames.size(), 700u);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    ASSERT_EQ(frames[i].header.seq, i);
    ASSERT_EQ(frames[i].sample(0, 0), samples[i]) << "sample " << i;
    ASSERT_TRUE(frames[i].header.flags & kFlagReplayed);
    ASSERT_EQ((frames[i].header.flags & kFlagClipped) != 0, samples[i] == 0 || samples[i] == 4095);
  }
  ASSERT_TRUE(error.has_value()) << "the end of the replay was not noticed";
  EXPECT_EQ(error->kind(), BoardError::Kind::kDisappeared) << error->what();
  EXPECT_EQ(sim.process->Wait(5s), 0);
  const auto stop = sim.process->WaitForLine(
      [](const std::string& l) { return l.find("\"event\":\"stop\"") != std::string::npos; }, 5s);
  ASSERT_TRUE(stop.has_value());
  const auto summary = nlohmann::json::parse(*stop);
  EXPECT_EQ(summary["reason"], "end of recording");
  EXPECT_EQ(summary["frames_sent"], 700);
}

TEST(SimEmg, LoopedCsvReplayOnTwoChannels) {
  std::string text = "emg\n";
  for (int i = 0; i < 300; ++i) text += std::to_string((i * 37) % 1024) + "\n";
  const std::string path = WriteFile("loop.csv", text);
  Sim sim = StartSim("loop", {"--replay", path, "--loop", "--channels", "2", "--rate", "2000",
                              "--start-delay", "0.5"});
  ASSERT_FALSE(sim.start.is_null());
  EXPECT_EQ(sim.start["sample_rate_hz"], 2000.0);
  EXPECT_EQ(sim.start["adc_bits"], 10);  // a CSV says nothing: the schema's default
  EXPECT_FALSE(sim.start.contains("frames"));
  BoardReader reader(sim.start["link"].get<std::string>());
  const std::vector<Received> frames = ReadUntil(reader, 899, 10s);
  ASSERT_EQ(frames.size(), 900u);
  for (const Received& r : frames) {
    const std::uint32_t seq = r.frame.header.seq;
    ASSERT_EQ(r.frame.header.channel_count, 2);
    ASSERT_EQ(r.frame.sample(0, 0), (seq % 300) * 37 % 1024) << seq;
    ASSERT_EQ(r.frame.sample(0, 1), r.frame.sample(0, 0));
  }
  EXPECT_EQ(sim.process->Stop(), 0);
}

TEST(SimEmg, StoppedSimulatorIsSilenceAndAKilledOneDisappears) {
  const std::string scenario = WriteFile("kill.txtpb", kScenario);
  Sim sim = StartSim("kill", {"--scenario", scenario});
  ASSERT_FALSE(sim.start.is_null());
  BoardReader reader(sim.start["link"].get<std::string>());
  const std::vector<Received> before = ReadUntil(reader, 400, 10s);
  ASSERT_FALSE(before.empty());
  ASSERT_GE(before.back().frame.header.seq, 400u);

  // SIGSTOP: the board goes quiet; the reader says so after its silence timeout (250 ms).
  ASSERT_TRUE(sim.process->Signal(SIGSTOP));
  const auto stopped_at = Clock::now();
  std::optional<BoardError> silence;
  Frame frame;
  while (Clock::now() - stopped_at < 5s && !silence) {
    try {
      reader.Read(frame, 20ms);
    } catch (const BoardError& e) {
      silence = e;
    }
  }
  ASSERT_TRUE(silence.has_value());
  EXPECT_EQ(silence->kind(), BoardError::Kind::kSilent) << silence->what();
  EXPECT_LT(Clock::now() - stopped_at, 2s);
  std::this_thread::sleep_for(300ms);

  // SIGCONT: frames flow again; the stall was longer than the board's catch-up window, so
  // frames were lost and the next one says so.
  ASSERT_TRUE(sim.process->Signal(SIGCONT));
  bool resumed_with_gap = false;
  const auto resumed_at = Clock::now();
  while (Clock::now() - resumed_at < 5s && !resumed_with_gap) {
    try {
      if (reader.Read(frame, 20ms) && frame.samples_lost_before > 0) {
        resumed_with_gap = true;
        EXPECT_TRUE(frame.header.flags & kFlagOverrun);
        EXPECT_TRUE(frame.had_issue(DecodeIssue::kSequenceGap));
      }
    } catch (const BoardError& e) {
      // Still silent until the simulator is scheduled again: reported once per period.
      ASSERT_EQ(e.kind(), BoardError::Kind::kSilent) << e.what();
    }
  }
  EXPECT_TRUE(resumed_with_gap);
  EXPECT_GT(reader.stats().frames_lost, 100u);

  // SIGKILL: the pty vanishes; the reader reports it at once instead of hanging.
  ASSERT_TRUE(sim.process->Signal(SIGKILL));
  const auto killed_at = Clock::now();
  std::optional<BoardError> gone;
  while (Clock::now() - killed_at < 5s && !gone) {
    try {
      reader.Read(frame, 20ms);
    } catch (const BoardError& e) {
      if (e.kind() == BoardError::Kind::kDisappeared) gone = e;
    }
  }
  ASSERT_TRUE(gone.has_value());
  EXPECT_NE(std::string(gone->what()).find("disappeared"), std::string::npos);
  EXPECT_LT(Clock::now() - killed_at, 1s);
  EXPECT_EQ(sim.process->Wait(5s), 128 + SIGKILL);
}

}  // namespace
}  // namespace tentacle::board::sim_emg_test
