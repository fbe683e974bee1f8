// tentacle-sim-emg as a process, read through the real host reader (BoardReader on the pty it
// links in the test's temp dir), on its synthetic stream: the command line, the start line,
// ~1.3 s of frames at 1 kHz with no gaps, the time contract start + seq / rate, amplitude rising
// in the contraction phase, a shared --start-at-ns, and byte-identical streams for the same
// seed. Replay and a stopped or killed simulator are in sim_emg_replay_test.cc. Every wait has
// a hard timeout; ChildProcess ends every process.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim_emg_test_util.h"
#include "tentacle/board/board_reader.h"
#include "tentacle/board/frame.h"

namespace tentacle::board::sim_emg_test {
namespace {

using namespace std::chrono_literals;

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

}  // namespace
}  // namespace tentacle::board::sim_emg_test
