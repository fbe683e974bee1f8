// tentacle-sim-dynamixel as a process, driven by the real driver through the pty link: the
// contact event of a scenario against the driver's own readings, overload shutdown at the
// full-coil stop cleared by Reboot, and Return Delay Time and baud pacing measured on the wire.
// The driver's commands, the watchdog, CRC errors and the command line are in
// sim_dynamixel_test.cc. Every wait has a hard timeout.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim_dynamixel_test_util.h"
#include "tentacle/dynamixel/bus.h"
#include "tentacle/dynamixel/control_table.h"
#include "tentacle/dynamixel/protocol.h"
#include "tentacle/dynamixel/xm430_driver.h"

namespace tentacle::testing::sim_dynamixel_test {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// A 500 ms bus watchdog, so a stall of the shared test machine does not stop the motors.
dynamixel::Xm430Options RobustOptions() {
  dynamixel::Xm430Options options;
  options.bus_watchdog_units = 25;
  return options;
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

}  // namespace
}  // namespace tentacle::testing::sim_dynamixel_test
