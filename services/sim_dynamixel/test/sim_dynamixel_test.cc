// tentacle-sim-dynamixel as a process, driven by the REAL driver (SerialPort + Bus + Xm430Pair)
// through the pty link: configure, torque, velocity commands and the states read back, the bus
// watchdog stopping the motors when the host goes quiet and ClearWatchdog() resuming, a bad CRC
// answered with CRC Error, Return Delay Time and baud pacing measured on the wire, the contact
// event against the driver's own readings, overload shutdown cleared by Reboot, and the
// simulator killed mid-stream giving a BusError at once. Every wait has a hard timeout and the
// ChildProcess destructor ends the simulator whatever happens.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "process.h"
#include "tentacle/dynamixel/bus.h"
#include "tentacle/dynamixel/control_table.h"
#include "tentacle/dynamixel/protocol.h"
#include "tentacle/dynamixel/xm430_driver.h"
#include "tentacle/serial/serial_port.h"

namespace tentacle::testing {
namespace {

namespace xm = dynamixel::xm430;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr double kPi = 3.14159265358979323846;

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

bool IsEvent(const std::string& line, const std::string& event) {
  return line.find("\"event\":\"" + event + "\"") != std::string::npos;
}

/// The simulator on its own link in the test's temporary directory.
class Simulator {
 public:
  explicit Simulator(const std::string& name, std::vector<std::string> extra = {},
                     int baud = 1'000'000)
      : baud_(baud) {
    dir_ = ::testing::TempDir() + "/simdxl-" + name + "-" + std::to_string(::getpid());
    link_ = dir_ + "/dxl";
    stderr_path_ = dir_ + ".stderr.txt";
    // The test drives it from an ordinary thread, so the simulator runs under the default
    // scheduler too (on a rig both run in real time, docs/realtime.md).
    std::vector<std::string> args = {"--link", link_, "--baud", std::to_string(baud),
                                     "--rt-priority", "0"};
    args.insert(args.end(), extra.begin(), extra.end());
    process_ = std::make_unique<ChildProcess>(BinPath("tentacle-sim-dynamixel"), args,
                                              std::vector<std::string>{}, stderr_path_);
    ready_ = process_
                 ->WaitForLine([](const std::string& l) { return IsEvent(l, "ready"); },
                               milliseconds(10000))
                 .has_value();
  }

  ~Simulator() {
    process_.reset();  // ends the simulator (SIGTERM, then SIGKILL)
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);  // a killed simulator leaves its link behind
    std::filesystem::remove(stderr_path_, ec);
  }
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  bool ready() const { return ready_; }
  const std::string& link() const { return link_; }
  ChildProcess& process() { return *process_; }
  std::string Stderr() const {
    std::ifstream in(stderr_path_);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  std::unique_ptr<dynamixel::Bus> OpenBus() const {
    return std::make_unique<dynamixel::Bus>(serial::SerialPort(link_, baud_), milliseconds(250));
  }

 private:
  int baud_;
  std::string dir_;
  std::string link_;
  std::string stderr_path_;
  std::unique_ptr<ChildProcess> process_;
  bool ready_ = false;
};

struct Reading {
  std::int64_t t_ns;
  std::array<dynamixel::ServoState, 2> states;
};

/// Cycles every ~2 ms for `duration`, as the actuation loop would.
std::vector<Reading> RunFor(dynamixel::Xm430Pair& pair, const std::array<double, 2>& goal,
                            milliseconds duration) {
  std::vector<Reading> readings;
  const auto end = Clock::now() + duration;
  auto next = Clock::now();
  while (Clock::now() < end) {
    Reading reading{};
    pair.Cycle(goal, reading.states);
    reading.t_ns = NowNs();
    readings.push_back(reading);
    next += milliseconds(2);
    std::this_thread::sleep_until(next);
  }
  return readings;
}

double Mean(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return v.empty() ? std::nan("") : sum / static_cast<double>(v.size());
}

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

/// A 500 ms bus watchdog, so a stall of the shared test machine does not stop the motors.
dynamixel::Xm430Options RobustOptions() {
  dynamixel::Xm430Options options;
  options.bus_watchdog_units = 25;
  return options;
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

TEST(SimDynamixel, ContactEventMatchesTheDriversReadings) {
  const std::string scenario =
      std::string(TENTACLE_SOURCE_DIR) + "/deploy/scenarios/grasp_200g.txtpb";
  Simulator sim("contact", {"--scenario", scenario});
  ASSERT_TRUE(sim.ready()) << sim.Stderr();
  auto bus = sim.OpenBus();
  dynamixel::Xm430Pair pair(*bus, RobustOptions());
  pair.Configure();
  pair.EnableTorque(true);
  const std::int64_t start_ns = NowNs();
  const auto readings = RunFor(pair, {3.0, -3.0}, milliseconds(3000));
  pair.SafeStop();
  auto line = sim.process().WaitForLine([](const std::string& l) { return IsEvent(l, "contact"); },
                                        milliseconds(2000));
  ASSERT_TRUE(line.has_value()) << sim.Stderr();
  const auto event = nlohmann::json::parse(*line);
  const std::int64_t contact_ns = event["t_ns"].get<std::int64_t>();
  EXPECT_GT(contact_ns, start_ns);
  EXPECT_LT(contact_ns, readings.back().t_ns);
  EXPECT_NEAR(event["motor_deg"].get<double>(), 350.0, 2.0);
  // The driver read ~350 degrees at that moment, and a rising current after it.
  std::vector<double> before, after;
  double position_at_contact_deg = std::nan("");
  for (const auto& r : readings) {
    const double dt_s = static_cast<double>(r.t_ns - contact_ns) * 1e-9;
    if (std::isnan(position_at_contact_deg) && dt_s >= 0.0) {
      position_at_contact_deg = r.states[0].position_rad * 180.0 / kPi;
    }
    if (dt_s > -0.6 && dt_s < -0.1) before.push_back(r.states[0].current_ma);
    if (dt_s > 0.2 && dt_s < 0.4) after.push_back(r.states[0].current_ma);
  }
  EXPECT_NEAR(position_at_contact_deg, 350.0, 8.0);
  ASSERT_FALSE(before.empty());
  ASSERT_FALSE(after.empty());
  EXPECT_GT(Mean(after) - Mean(before), 100.0);
}

TEST(SimDynamixel, StallAtTheStopShutsDownAndRebootClears) {
  Simulator sim("overload");
  ASSERT_TRUE(sim.ready()) << sim.Stderr();
  auto bus = sim.OpenBus();
  dynamixel::Xm430Pair pair(*bus, RobustOptions());
  pair.Configure();
  pair.EnableTorque(true);
  // Coil at 7 rad/s into the full-coil stop (615 degrees in ~1.6 s) and keep pushing.
  std::array<dynamixel::ServoState, 2> states{};
  bool healthy = true;
  const auto end = Clock::now() + milliseconds(8000);
  while (healthy && Clock::now() < end) {
    healthy = pair.Cycle({7.0, -7.0}, states);
    std::this_thread::sleep_for(milliseconds(2));
  }
  ASSERT_FALSE(healthy) << "no shutdown after 8 s against the stop";
  EXPECT_NE(states[0].error & dynamixel::kAlertBit, 0);
  EXPECT_EQ(pair.HardwareError(1), xm::kOverloadError);
  EXPECT_TRUE(sim.process()
                  .WaitForLine([](const std::string& l) { return IsEvent(l, "shutdown"); },
                               milliseconds(2000))
                  .has_value());
  try {
    bus->Write1(1, xm::kTorqueEnable.address, 1);
    ADD_FAILURE() << "torque came back without a reboot";
  } catch (const dynamixel::BusError& e) {
    EXPECT_EQ(e.kind(), dynamixel::BusError::Kind::kStatus);
  }
  bus->Reboot(1);
  EXPECT_EQ(pair.HardwareError(1), 0);
  bus->Write1(1, xm::kTorqueEnable.address, 1);
}

/// Median round trip of a Ping, us.
double PingRoundTripUs(dynamixel::Bus& bus, int count) {
  std::vector<double> times;
  for (int i = 0; i < count; ++i) {
    const auto t0 = Clock::now();
    bus.Ping(1);
    times.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

TEST(SimDynamixel, RepliesArePacedByBaudAndReturnDelayTime) {
  Simulator sim("pacing", {}, 57600);
  ASSERT_TRUE(sim.ready()) << sim.Stderr();
  auto bus = sim.OpenBus();
  bus->Write1(1, xm::kReturnDelayTime.address, 0);
  // Ping (10 bytes) + its status (14 bytes) = 240 bits x 10 / 57600 = 4.17 ms on the wire.
  const double no_delay_us = PingRoundTripUs(*bus, 21);
  EXPECT_GT(no_delay_us, 4100.0);
  EXPECT_LT(no_delay_us, 9000.0);
  bus->Write1(1, xm::kReturnDelayTime.address, 250);  // 500 us
  const double delayed_us = PingRoundTripUs(*bus, 21);
  EXPECT_GT(delayed_us - no_delay_us, 350.0);
  EXPECT_LT(delayed_us - no_delay_us, 1500.0);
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
}  // namespace tentacle::testing
