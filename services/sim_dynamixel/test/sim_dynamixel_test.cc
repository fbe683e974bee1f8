// tentacle-sim-dynamixel as a process, driven by the REAL driver (SerialPort + Bus + Xm430Pair)
// through the pty link: configure, torque, velocity commands and the states read back, the bus
// watchdog stopping the motors when the host goes quiet and ClearWatchdog() resuming, a bad CRC
// answered with CRC Error, the simulator killed mid-stream giving a BusError at once, SIGTERM and
// the command line. The contact, the stall and the wire timing are in
// sim_dynamixel_physics_test.cc. Every wait has a hard timeout and the ChildProcess destructor
// ends the simulator whatever happens.
#include <gtest/gtest.h>
#include <signal.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "process.h"
#include "sim_dynamixel_test_util.h"
#include "tentacle/dynamixel/bus.h"
#include "tentacle/dynamixel/control_table.h"
#include "tentacle/dynamixel/protocol.h"
#include "tentacle/dynamixel/xm430_driver.h"

namespace tentacle::testing::sim_dynamixel_test {
namespace {

double StdDev(const std::vector<double>& v) {
  const double mean = Mean(v);
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(v.size()));
}

double Slope(const std::vector<double>& t, const std::vector<double>& y) {
  const double mt = Mean(t), my = Mean(y);
  double num = 0.0, den = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    num += (t[i] - mt) * (y[i] - my);
    den += (t[i] - mt) * (t[i] - mt);
  }
  return num / den;
}

TEST(SimDynamixel, RealDriverCoilsWatchdogStopsCrcErrorAndKill) {
  Simulator sim("driver");
  ASSERT_TRUE(sim.ready()) << sim.Stderr();
  auto bus = sim.OpenBus();
  dynamixel::Xm430Options options;
  // 200 ms: long enough that a busy shared machine does not trip it while the test talks.
  options.bus_watchdog_units = 10;
  dynamixel::Xm430Pair pair(*bus, options);
  const auto firmware = pair.Configure();
  EXPECT_EQ(firmware[0], 46);
  EXPECT_EQ(firmware[1], 46);
  pair.EnableTorque(true);

  // One second of coiling: servo 1 reels in (+), servo 2 pays out (-).
  const auto readings = RunFor(pair, {1.0, -1.0}, milliseconds(1000));
  ASSERT_GT(readings.size(), 200u);
  const auto& first = readings.front().states;
  const auto& last = readings.back().states;
  EXPECT_GT(last[0].position_rad - first[0].position_rad, 0.8);
  EXPECT_LT(last[1].position_rad - first[1].position_rad, -0.8);
  EXPECT_NEAR(last[0].velocity_rad_s, 1.0, 0.1);
  EXPECT_NEAR(last[1].velocity_rad_s, -1.0, 0.1);
  EXPECT_EQ(last[0].error, 0);
  // Coiling freely, the current is flat: baseline + friction, noise of a few mA.
  std::vector<double> t, current;
  const double t0 = static_cast<double>(readings.front().t_ns) * 1e-9;
  for (const auto& r : readings) {
    const double ts = static_cast<double>(r.t_ns) * 1e-9 - t0;
    if (ts < 0.3) continue;
    t.push_back(ts);
    current.push_back(r.states[0].current_ma);
  }
  EXPECT_GT(Mean(current), 50.0);
  EXPECT_LT(Mean(current), 110.0);
  EXPECT_LT(StdDev(current), 15.0);
  EXPECT_LT(std::abs(Slope(t, current)), 40.0);  // mA/s

  // The host goes quiet: after 200 ms the bus watchdog stops both motors.
  std::this_thread::sleep_for(milliseconds(600));
  int trips = 0;
  while (sim.process().WaitForLine([](const std::string& l) { return IsEvent(l, "watchdog"); },
                                   milliseconds(2000))) {
    if (++trips == 2) break;
  }
  EXPECT_EQ(trips, 2);
  std::uint8_t watchdog = 0;
  bus->Read(1, xm::kBusWatchdog.address, 1, &watchdog);
  EXPECT_EQ(watchdog, 0xFF);  // reads -1
  std::uint8_t raw[4];
  bus->Read(1, xm::kPresentVelocity.address, 4, raw);
  EXPECT_LT(std::abs(xm::VelocityRadS(static_cast<std::int32_t>(dynamixel::GetU32(raw)))), 0.05);
  try {
    bus->Write4(1, xm::kGoalVelocity.address, 40);
    ADD_FAILURE() << "a goal write after a watchdog trip was accepted";
  } catch (const dynamixel::BusError& e) {
    EXPECT_EQ(e.kind(), dynamixel::BusError::Kind::kStatus);
    EXPECT_NE(std::string(e.what()).find("Data Range Error"), std::string::npos) << e.what();
  }

  // ClearWatchdog() and the next cycles move again.
  pair.ClearWatchdog();
  bus->Read(1, xm::kBusWatchdog.address, 1, &watchdog);
  EXPECT_EQ(watchdog, 10);
  const auto resumed = RunFor(pair, {1.0, -1.0}, milliseconds(400));
  EXPECT_NEAR(resumed.back().states[0].velocity_rad_s, 1.0, 0.1);
  EXPECT_NEAR(resumed.back().states[1].velocity_rad_s, -1.0, 0.1);

  // A Ping to ID 1 with a damaged CRC: ID 1 answers CRC Error.
  dynamixel::PacketBuffer ping;
  dynamixel::EncodePing(1, ping);
  ping.bytes[ping.size - 2] ^= 0xFF;
  bus->port().Write(ping.data(), ping.size);
  dynamixel::Decoder decoder;
  dynamixel::Packet reply;
  bool got = false;
  const auto deadline = Clock::now() + milliseconds(500);
  while (!got && Clock::now() < deadline) {
    std::uint8_t chunk[64];
    const std::size_t n = bus->port().Read(chunk, sizeof(chunk), std::chrono::microseconds(20000));
    decoder.Feed(chunk, n);
    while (!got && decoder.Next(reply)) got = reply.is_status() && reply.id == 1;
  }
  ASSERT_TRUE(got) << "no status for the damaged Ping";
  EXPECT_EQ(reply.error & 0x7F, static_cast<int>(dynamixel::StatusError::kCrcError));

  // The simulator dies mid-stream: the driver reports it at once, no hang.
  ASSERT_TRUE(sim.process().Signal(SIGKILL));
  ASSERT_TRUE(sim.process().Wait(milliseconds(3000)).has_value());
  const auto killed = Clock::now();
  bool thrown = false;
  std::array<dynamixel::ServoState, 2> states{};
  while (!thrown && Clock::now() - killed < milliseconds(3000)) {
    try {
      pair.Cycle({1.0, -1.0}, states);
    } catch (const dynamixel::BusError& e) {
      thrown = true;
      EXPECT_EQ(e.kind(), dynamixel::BusError::Kind::kSerial) << e.what();
    }
  }
  EXPECT_TRUE(thrown);
  EXPECT_LT(Clock::now() - killed, milliseconds(1000));
}

TEST(SimDynamixel, SigtermEndsCleanlyAndRemovesTheLink) {
  Simulator sim("sigterm");
  ASSERT_TRUE(sim.ready()) << sim.Stderr();
  ASSERT_TRUE(std::filesystem::is_symlink(sim.link()));
  EXPECT_EQ(sim.process().Stop(milliseconds(3000)), 0);
  EXPECT_FALSE(std::filesystem::exists(sim.link()));
}

TEST(SimDynamixel, CommandLine) {
  {
    ChildProcess help(BinPath("tentacle-sim-dynamixel"), {"--help"});
    // Read to the end of the output first: the exit can be seen before the last lines are.
    std::string out;
    while (auto line = help.NextLine(milliseconds(5000))) out += *line + "\n";
    EXPECT_EQ(help.Wait(milliseconds(5000)), 0);
    for (const char* flag : {"--link", "--baud", "--scenario", "--help"}) {
      EXPECT_NE(out.find(flag), std::string::npos) << flag;
    }
  }
  const std::string err = ::testing::TempDir() + "/simdxl-cli.stderr.txt";
  ChildProcess bad_baud(BinPath("tentacle-sim-dynamixel"), {"--baud", "12345"}, {}, err);
  EXPECT_EQ(bad_baud.Wait(milliseconds(5000)), 2);
  ChildProcess bad_flag(BinPath("tentacle-sim-dynamixel"), {"--bogus"}, {}, err);
  EXPECT_EQ(bad_flag.Wait(milliseconds(5000)), 2);
  ChildProcess missing(BinPath("tentacle-sim-dynamixel"),
                       {"--scenario", ::testing::TempDir() + "/no-such-scenario.txtpb"}, {}, err);
  EXPECT_EQ(missing.Wait(milliseconds(5000)), 1);
}

}  // namespace
}  // namespace tentacle::testing::sim_dynamixel_test
