// tentacle-sim-emg as a process, read through the real host reader (BoardReader on the pty it
// links in the test's temp dir): the start line, ~1.3 s of frames at 1 kHz with no gaps, the
// time contract start + seq / rate, amplitude rising in the contraction phase, byte-identical
// streams for the same seed, exact replay of a small recording (and looping), and a simulator
// that is stopped, killed or ends: silence and disappearance are reported, nothing hangs. Every
// wait has a hard timeout; ChildProcess ends every process.
#include <gtest/gtest.h>
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "process.h"
#include "tentacle/board/board_reader.h"
#include "tentacle/board/frame.h"
#include "tentacle/board/random.h"

namespace tentacle::board {
namespace {

using namespace std::chrono_literals;
using tentacle::testing::BinPath;
using tentacle::testing::ChildProcess;
using Clock = std::chrono::steady_clock;

// Per process: builds in other directories may run this test at the same time.
std::string TempPath(const std::string& name) {
  static const std::string dir = [] {
    std::string base = ::testing::TempDir();
    if (!base.empty() && base.back() == '/') base.pop_back();
    const std::string d = base + "/sim_emg_test." + std::to_string(::getpid());
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir + "/" + name;
}

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = TempPath(name);
  std::ofstream(path) << text;
  return path;
}

std::int64_t RealNowNs() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

// Rest 0.6 s, contraction at 0.7 for 0.6 s, rest: quiet apart from the EMG and a little noise.
const char* kScenario = R"(
  name: "sim-emg test" seed: 7
  emg { adc_bits: 12 dc_offset_counts: 2048 mvc_amplitude_counts: 300 rest_noise_counts: 2
        hum_amplitude_counts: 0 artefact_rate_per_s: 0 }
  phases { label: "rest" duration_s: 0.6 }
  phases { label: "contract" duration_s: 0.6 start_activation: 0.7 }
  phases { label: "relax" duration_s: 2 }
)";

struct Sim {
  std::unique_ptr<ChildProcess> process;
  nlohmann::json start;
};

// Starts the simulator and waits for its start line.
Sim StartSim(const std::string& tag, std::vector<std::string> args) {
  Sim sim;
  args.insert(args.begin(), {"--link", TempPath(tag + ".link"), "--log-level", "warn"});
  sim.process = std::make_unique<ChildProcess>(
      BinPath("tentacle-sim-emg"), args, std::vector<std::string>{}, TempPath(tag + ".stderr"));
  const auto line = sim.process->WaitForLine(
      [](const std::string& l) { return l.find("\"event\":\"start\"") != std::string::npos; }, 10s);
  if (!line) {
    ADD_FAILURE() << "no start line from tentacle-sim-emg (" << tag << ")";
    return sim;
  }
  sim.start = nlohmann::json::parse(*line);
  return sim;
}

struct Received {
  Frame frame;
  std::int64_t arrival_real_ns;
};

// Reads until `until_seq` has arrived or `limit` passes.
std::vector<Received> ReadUntil(BoardReader& reader, std::uint32_t until_seq,
                                std::chrono::milliseconds limit) {
  std::vector<Received> out;
  const auto give_up = Clock::now() + limit;
  Frame frame;
  while (Clock::now() < give_up) {
    if (!reader.Read(frame, 20ms)) continue;
    out.push_back({frame, RealNowNs()});
    if (frame.header.seq >= until_seq) break;
  }
  return out;
}

double Rms(const std::vector<Received>& frames, std::uint32_t from, std::uint32_t to) {
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (const Received& r : frames) {
    if (r.frame.header.seq < from || r.frame.header.seq >= to) continue;
    const double v = r.frame.sample(0, 0);
    sum += v;
    sum2 += v * v;
    ++n;
  }
  if (n == 0) return 0.0;
  const double mean = sum / n;
  return std::sqrt(std::max(0.0, sum2 / n - mean * mean));
}

TEST(SimEmg, HelpAndCommandLineErrors) {
  {
    ChildProcess help(BinPath("tentacle-sim-emg"), {"--help"});
    const auto line = help.WaitForLine(
        [](const std::string& l) { return l.find("--link") != std::string::npos; }, 10s);
    EXPECT_TRUE(line.has_value());
    EXPECT_EQ(help.Wait(10s), 0);
  }
  const std::string scenario = WriteFile("ok.txtpb", kScenario);
  const std::string bad = WriteFile("bad.txtpb", "emg { channel_count: 20 }");
  const std::string unknown = WriteFile("unknown.txtpb", "emg { bogus_field: 1 }");
  struct Case {
    std::vector<std::string> args;
    int exit_code;
  };
  const std::string link = TempPath("cli.link");
  for (const Case& c :
       {Case{{"--bogus"}, 2}, Case{{"--scenario", scenario}, 2}, Case{{"--link", link}, 2},
        Case{{"--link", link, "--scenario", scenario, "--loop"}, 2},
        Case{{"--link", link, "--scenario", scenario, "--channels", "17"}, 2},
        Case{{"--link", link, "--scenario", scenario, "--start-at-ns", "soon"}, 2},
        Case{{"--link", link, "--scenario", TempPath("missing.txtpb")}, 1},
        Case{{"--link", link, "--scenario", bad}, 1},
        Case{{"--link", link, "--scenario", unknown}, 1},
        Case{{"--link", link, "--scenario", scenario, "--rate", "500"}, 1},
        Case{{"--link", link, "--replay", TempPath("missing.txt")}, 1}}) {
    ChildProcess child(BinPath("tentacle-sim-emg"), c.args, {}, TempPath("cli.stderr"));
    EXPECT_EQ(child.Wait(10s), c.exit_code) << ::testing::PrintToString(c.args);
  }
  ChildProcess child(BinPath("tentacle-sim-emg"), {"--link", link, "--scenario", unknown}, {},
                     TempPath("unknown.stderr"));
  EXPECT_EQ(child.Wait(10s), 1);
  std::ifstream err(TempPath("unknown.stderr"));
  std::string text, line;
  while (std::getline(err, line)) text += line + "\n";
  EXPECT_NE(text.find("bogus_field"), std::string::npos) << text;
}

TEST(SimEmg, StreamsAtTheRateWithoutGapsAndTheAmplitudeRisesInTheContraction) {
  const std::string scenario = WriteFile("stream.txtpb", kScenario);
  Sim sim = StartSim("stream", {"--scenario", scenario, "--start-delay", "0.5"});
  ASSERT_TRUE(sim.process);
  ASSERT_FALSE(sim.start.is_null());
  EXPECT_EQ(sim.start["mode"], "synthetic");
  EXPECT_EQ(sim.start["sample_rate_hz"], 1000.0);
  EXPECT_EQ(sim.start["channel_count"], 1);
  EXPECT_EQ(sim.start["adc_bits"], 12);
  EXPECT_EQ(sim.start["seed"], 7);
  const std::int64_t start_ns = sim.start["start_time_ns"];

  BoardReader reader(sim.start["link"].get<std::string>());
  const std::vector<Received> frames = ReadUntil(reader, 1299, 10s);
  ASSERT_FALSE(frames.empty());
  // The reader was open before sample 0, so everything from seq 0 arrived.
  EXPECT_EQ(frames.front().frame.header.seq, 0u);
  EXPECT_EQ(frames.back().frame.header.seq, 1299u);
  EXPECT_EQ(frames.size(), 1300u);
  EXPECT_EQ(reader.stats().sequence_gaps, 0u);
  EXPECT_EQ(reader.stats().frames_lost, 0u);
  EXPECT_EQ(reader.stats().rejected_frames(), 0u);
  EXPECT_EQ(reader.stats().bytes_discarded, 0u);
  for (const Received& r : frames) {
    ASSERT_TRUE(r.frame.header.flags & kFlagSynthetic);
    ASSERT_EQ(r.frame.header.adc_bits, 12);
  }

  // The rate: frames arrive one per millisecond (a least-squares slope of arrival on seq).
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(frames.size());
  std::vector<double> latency_ms;
  for (const Received& r : frames) {
    const double x = r.frame.header.seq;
    const double y = static_cast<double>(r.arrival_real_ns - start_ns) / 1e6;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    latency_ms.push_back(y - x);  // arrival minus acquisition time (start + seq / rate)
  }
  const double ms_per_frame = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  EXPECT_NEAR(ms_per_frame, 1.0, 0.03);
  std::sort(latency_ms.begin(), latency_ms.end());
  EXPECT_GT(latency_ms.front(), -1.0) << "a frame arrived before it was acquired";
  EXPECT_LT(latency_ms[latency_ms.size() / 2], 20.0) << "median latency";

  // Rest (0..0.6 s) against contraction at 0.7 (0.6..1.2 s), away from the edges.
  const double rest = Rms(frames, 100, 550);
  const double contraction = Rms(frames, 700, 1150);
  EXPECT_LT(rest, 4.0);
  EXPECT_GT(contraction, 150.0);
  EXPECT_GT(contraction, 20.0 * rest);

  EXPECT_EQ(sim.process->Stop(), 0);
  const auto stop = sim.process->WaitForLine(
      [](const std::string& l) { return l.find("\"event\":\"stop\"") != std::string::npos; }, 5s);
  ASSERT_TRUE(stop.has_value());
  const auto summary = nlohmann::json::parse(*stop);
  EXPECT_EQ(summary["reason"], "signal");
  EXPECT_GE(summary["frames_sent"].get<std::uint64_t>(), 1300u);
  EXPECT_EQ(summary["frames_dropped_unread"], 0);
}

TEST(SimEmg, StartsAtASharedTimeZero) {
  // Several simulators share scenario time zero: sample 0 is acquired at --start-at-ns.
  const std::string scenario = WriteFile("start_at.txtpb", kScenario);
  const std::int64_t start_at_ns = RealNowNs() + 700'000'000;
  Sim sim =
      StartSim("start_at", {"--scenario", scenario, "--start-at-ns", std::to_string(start_at_ns)});
  ASSERT_FALSE(sim.start.is_null());
  EXPECT_EQ(sim.start["start_time_ns"].get<std::int64_t>(), start_at_ns);
  BoardReader reader(sim.start["link"].get<std::string>());
  const std::vector<Received> frames = ReadUntil(reader, 99, 10s);
  ASSERT_EQ(frames.size(), 100u);
  EXPECT_EQ(frames.front().frame.header.seq, 0u);
  EXPECT_GE(frames.front().arrival_real_ns, start_at_ns - 1'000'000);
  EXPECT_LT(frames.front().arrival_real_ns, start_at_ns + 100'000'000);
  EXPECT_EQ(sim.process->Stop(), 0);
}

TEST(SimEmg, SameSeedGivesTheSameBytesAnotherSeedDoesNot) {
  // The schema's defaults: hum, electrode noise and artefacts all on.
  const std::string a = WriteFile("seed7.txtpb", R"(seed: 7 emg { artefact_rate_per_s: 5 }
      phases { duration_s: 0.3 } phases { duration_s: 1 start_activation: 0.5 })");
  const std::string b = WriteFile("seed8.txtpb", R"(seed: 8 emg { artefact_rate_per_s: 5 }
      phases { duration_s: 0.3 } phases { duration_s: 1 start_activation: 0.5 })");
  Sim first = StartSim("seed-a", {"--scenario", a, "--start-delay", "0.4", "--channels", "2"});
  Sim second = StartSim("seed-b", {"--scenario", a, "--start-delay", "0.4", "--channels", "2"});
  Sim other = StartSim("seed-c", {"--scenario", b, "--start-delay", "0.4", "--channels", "2"});
  ASSERT_FALSE(first.start.is_null() || second.start.is_null() || other.start.is_null());
  BoardReader ra(first.start["link"].get<std::string>());
  BoardReader rb(second.start["link"].get<std::string>());
  BoardReader rc(other.start["link"].get<std::string>());
  auto bytes_of = [](BoardReader& reader) {
    std::map<std::uint32_t, std::vector<std::uint8_t>> by_seq;
    for (const Received& r : ReadUntil(reader, 1199, 10s)) {
      FrameBuffer buffer;
      EXPECT_TRUE(EncodeFrame(r.frame.header, r.frame.samples.data(), buffer));
      by_seq[r.frame.header.seq].assign(buffer.bytes.begin(),
                                        buffer.bytes.begin() + static_cast<long>(buffer.size));
    }
    return by_seq;
  };
  const auto sa = bytes_of(ra), sb = bytes_of(rb), sc = bytes_of(rc);
  // Each reader opened a little after its simulator started: compare the seqs all three have.
  int common = 0, differing = 0;
  for (const auto& [seq, bytes] : sa) {
    if (sb.count(seq) == 0 || sc.count(seq) == 0) continue;
    ++common;
    EXPECT_EQ(bytes, sb.at(seq)) << "seq " << seq;
    differing += bytes != sc.at(seq);
  }
  EXPECT_GT(common, 900);
  EXPECT_GT(differing, common * 9 / 10);
}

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
}  // namespace tentacle::board
