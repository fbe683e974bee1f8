// tentacle-sim-band as a process, spoken to over its pty byte by byte like a terminal would:
// flags, the ready line, answers to good and bad frames, the CSV of on/change/off, and the clean
// shutdown that logs every tactor off.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "process.h"
#include "sim_band_process.h"
#include "tentacle/band/protocol.h"
#include "tentacle/serial/serial_port.h"

namespace tentacle::sim_band {
namespace {

using std::chrono::milliseconds;
using tentacle::testing::BinPath;
using tentacle::testing::ChildProcess;
using testing::ReadCsv;
using testing::StartSim;

// Writes `text` to the band and returns the first message of the answer (nullopt: none within
// `timeout`).
std::optional<band::Message> Ask(serial::SerialPort& port, band::Decoder& decoder,
                                 const std::string& text,
                                 milliseconds timeout = milliseconds(500)) {
  port.Write(reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    std::uint8_t buffer[128];
    const std::size_t n = port.Read(buffer, sizeof(buffer), milliseconds(20));
    for (std::size_t i = 0; i < n; ++i) {
      band::Message m;
      if (decoder.Push(buffer[i], m) == band::Decoder::Result::kMessage) return m;
    }
  }
  return std::nullopt;
}

std::string Text(const band::Message& m) {
  band::Frame frame;
  EXPECT_TRUE(band::Encode(m, frame));
  return std::string(frame.text());
}

std::string SetText(std::uint16_t seq, std::vector<std::uint8_t> intensity) {
  return Text(band::MakeSet(seq, intensity.data(), intensity.size()));
}

// A field of the ready line as text ("" when missing): strings as they are, numbers as written.
// (json::value() trips GCC 12's -Wnull-dereference inside nlohmann's headers.)
std::string Text(const nlohmann::json& line, const char* key) {
  const auto found = line.find(key);
  if (found == line.end()) return {};
  const auto* text = found->get_ptr<const std::string*>();
  return text != nullptr ? *text : found->dump();
}

TEST(SimBand, HelpAndBadFlags) {
  {
    ChildProcess help(BinPath("tentacle-sim-band"), {"--help"});
    EXPECT_EQ(help.Wait(milliseconds(5000)), 0);
    std::string all;
    for (const auto& line : help.AllLines()) all += line + "\n";
    for (const char* flag : {"--link", "--log", "--heartbeat-timeout-ms", "--tactors"}) {
      EXPECT_NE(all.find(flag), std::string::npos) << flag << " missing from\n" << all;
    }
  }
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--tactors", "9"},
                                               {"--tactors", "0"},
                                               {"--heartbeat-timeout-ms", "0"},
                                               {"--no-such-flag"},
                                               {"--tactors", "three"}}) {
    ChildProcess bad(BinPath("tentacle-sim-band"), args, {}, "/dev/null");
    EXPECT_EQ(bad.Wait(milliseconds(5000)), 2) << args[0];
  }
}

TEST(SimBand, ReadyLineNamesThePty) {
  auto sim = StartSim("sim_band_ready", {"--tactors", "5", "--heartbeat-timeout-ms", "300"});
  EXPECT_EQ(Text(sim.ready, "link"), sim.link);
  EXPECT_EQ(Text(sim.ready, "tactors"), "5");
  EXPECT_EQ(Text(sim.ready, "heartbeat_timeout_ms"), "300");
  EXPECT_EQ(Text(sim.ready, "device").rfind("/dev/pts/", 0), 0u) << sim.ready.dump();
  EXPECT_GT(std::stod("0" + Text(sim.ready, "start_realtime_s")), 1.6e9);
}

TEST(SimBand, AnswersLikeTheBand) {
  auto sim = StartSim("sim_band_answers");
  serial::SerialPort port(sim.link, band::kDefaultBaud);
  band::Decoder decoder;
  auto reply = Ask(port, decoder, "$Q,1*C09B\r\n");
  ASSERT_TRUE(reply);
  EXPECT_TRUE(band::SameMessage(*reply, band::MakeInfo(1, 3, 200))) << band::Describe(*reply);
  reply = Ask(port, decoder, "$S,7,255,128,0*87BC\r\n");
  ASSERT_TRUE(reply);
  EXPECT_EQ(Text(*reply), "$A,7,0,255,128,0*B52F\r\n");
  // A bad checksum is refused; garbage gets no answer; the band still answers afterwards.
  reply = Ask(port, decoder, "$S,8,255,128,1*87BC\r\n");
  ASSERT_TRUE(reply);
  EXPECT_TRUE(band::SameMessage(*reply, band::MakeError(band::Issue::kBadChecksum)));
  EXPECT_FALSE(Ask(port, decoder, "hello band\r\n", milliseconds(150)));
  reply = Ask(port, decoder, SetText(9, {1, 2, 3, 4}));
  ASSERT_TRUE(reply);
  EXPECT_TRUE(band::SameMessage(*reply, band::MakeError(band::Issue::kBadValue, 9)))
      << band::Describe(*reply);
  reply = Ask(port, decoder, Text(band::MakeHeartbeat(10)));
  ASSERT_TRUE(reply);
  EXPECT_EQ(reply->type, BAND_ACK);
  EXPECT_EQ(reply->seq, 10);
  EXPECT_EQ(reply->intensity[0], 255);
}

TEST(SimBand, LogsOnChangeOffAndShutdown) {
  auto sim = StartSim("sim_band_csv", {"--heartbeat-timeout-ms", "5000"});
  serial::SerialPort port(sim.link, band::kDefaultBaud);
  band::Decoder decoder;
  const double start = testing::RealtimeNow();
  ASSERT_TRUE(Ask(port, decoder, SetText(1, {200})));
  ASSERT_TRUE(Ask(port, decoder, SetText(2, {200, 100})));
  ASSERT_TRUE(Ask(port, decoder, SetText(3, {150, 100})));
  ASSERT_TRUE(Ask(port, decoder, SetText(4, {0, 100, 50})));
  // Rows are flushed as they happen: all four commands are readable while the band runs.
  auto rows = ReadCsv(sim.log);
  ASSERT_EQ(rows.size(), 5u);
  ASSERT_TRUE(sim.process->Signal(SIGTERM));
  EXPECT_EQ(sim.process->Wait(milliseconds(5000)), 0);
  rows = ReadCsv(sim.log);
  struct Expected {
    int tactor;
    const char* event;
    int intensity;
    const char* cause;
  };
  const std::vector<Expected> expected = {{1, "on", 200, "command"},     {2, "on", 100, "command"},
                                          {1, "change", 150, "command"}, {1, "off", 0, "command"},
                                          {3, "on", 50, "command"},      {2, "off", 0, "shutdown"},
                                          {3, "off", 0, "shutdown"}};
  ASSERT_EQ(rows.size(), expected.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].tactor, expected[i].tactor) << i;
    EXPECT_EQ(rows[i].event, expected[i].event) << i;
    EXPECT_EQ(rows[i].intensity, expected[i].intensity) << i;
    EXPECT_EQ(rows[i].cause, expected[i].cause) << i;
    EXPECT_GE(rows[i].t_s, start - 0.001) << i;
    if (i > 0) {
      EXPECT_GE(rows[i].t_s, rows[i - 1].t_s) << i;
    }
  }
  const auto stopped = sim.process->AllLines().back();
  EXPECT_NE(stopped.find("\"event\":\"stopped\""), std::string::npos) << stopped;
  EXPECT_NE(stopped.find("\"commands\":4"), std::string::npos) << stopped;
}

}  // namespace
}  // namespace tentacle::sim_band
