// The host driver against tentacle-sim-band as a separate process, as the haptics service will
// use the real band: tactor 1, then 1+2, then 1+2+3 (the paper's cumulative zones), each acked;
// the CSV shows the onsets in order with their intensities; heartbeats keep the pattern alive;
// when they stop the band logs all off within the timeout; a killed simulator is a "disappeared"
// error, not a hang.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "sim_band_process.h"
#include "tentacle/band/driver.h"

namespace tentacle::sim_band {
namespace {

using std::chrono::milliseconds;
using std::chrono::steady_clock;
using testing::CsvRow;
using testing::ReadCsv;
using testing::StartSim;
using testing::WaitForRows;

constexpr int kTimeoutMs = 200;
// Scheduling slack on two shared cores: the band may notice the lapse this much late.
constexpr double kSlackS = 0.15;

band::DriverConfig ConfigFor(const testing::Sim& sim) {
  band::DriverConfig config;
  config.device = sim.link;
  config.tactor_count = 3;
  return config;
}

std::size_t Count(const std::vector<CsvRow>& rows, const std::string& event) {
  std::size_t n = 0;
  for (const auto& row : rows) n += row.event == event ? 1 : 0;
  return n;
}

TEST(BandDriverSim, CumulativeZonesThenHeartbeatLapse) {
  auto sim = StartSim("band_driver_sim_zones",
                      {"--tactors", "3", "--heartbeat-timeout-ms", std::to_string(kTimeoutMs)});
  band::Driver driver(ConfigFor(sim));
  EXPECT_EQ(driver.info().heartbeat_timeout_ms, kTimeoutMs);

  // Zone 1, 2, 3: each new tactor joins the ones already on.
  const std::vector<std::vector<std::uint8_t>> zones = {{200}, {200, 180}, {200, 180, 160}};
  for (const auto& zone : zones) {
    const band::BandState& state = driver.Set(zone.data(), zone.size());
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_EQ(state.intensity[k], k < zone.size() ? zone[k] : 0) << "tactor " << k + 1;
    }
  }
  const double last_command_s = static_cast<double>(driver.state().ack_realtime_ns) * 1e-9;

  auto rows = ReadCsv(sim.log);
  ASSERT_EQ(rows.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(rows[k].tactor, static_cast<int>(k + 1));
    EXPECT_EQ(rows[k].event, "on");
    EXPECT_EQ(rows[k].intensity, zones[2][k]);
    EXPECT_EQ(rows[k].cause, "command");
    if (k > 0) {
      EXPECT_GT(rows[k].t_s, rows[k - 1].t_s);  // onsets in order, each its own time
    }
  }

  // No more heartbeats: the band turns everything off on its own.
  rows = WaitForRows(
      sim.log, [](const auto& r) { return Count(r, "off") >= 3; }, milliseconds(3000));
  ASSERT_EQ(rows.size(), 6u);
  for (std::size_t k = 3; k < 6; ++k) {
    EXPECT_EQ(rows[k].event, "off");
    EXPECT_EQ(rows[k].cause, "timeout");
    const double after_s = rows[k].t_s - last_command_s;
    // The band's timer starts when the last command arrives, just before its ack.
    EXPECT_GE(after_s, kTimeoutMs * 1e-3 - 0.02) << "off too early";
    EXPECT_LE(after_s, kTimeoutMs * 1e-3 + kSlackS) << "off too late";
  }
  // The next ack tells the host what happened.
  const band::BandState& state = driver.Heartbeat();
  EXPECT_EQ(state.timeouts, 1);
  EXPECT_EQ(state.intensity[0], 0);
}

TEST(BandDriverSim, HeartbeatsKeepThePatternAlive) {
  auto sim =
      StartSim("band_driver_sim_alive", {"--heartbeat-timeout-ms", std::to_string(kTimeoutMs)});
  band::Driver driver(ConfigFor(sim));
  driver.Set({255, 255});
  const auto until = steady_clock::now() + milliseconds(4 * kTimeoutMs);
  int heartbeats = 0;
  while (steady_clock::now() < until) {
    heartbeats += driver.HeartbeatIfDue() ? 1 : 0;
    std::this_thread::sleep_for(milliseconds(5));
  }
  EXPECT_GE(heartbeats, 10);
  const auto rows = ReadCsv(sim.log);
  EXPECT_EQ(Count(rows, "off"), 0u);
  EXPECT_EQ(driver.state().timeouts, 0);
}

TEST(BandDriverSim, StopTurnsEverythingOffAtOnce) {
  auto sim = StartSim("band_driver_sim_stop", {"--heartbeat-timeout-ms", "10000"});
  {
    band::Driver driver(ConfigFor(sim));
    driver.Set({10, 20, 30});
  }  // destruction: all off, not a lapse 10 s later
  const auto rows = WaitForRows(
      sim.log, [](const auto& r) { return Count(r, "off") >= 3; }, milliseconds(1000));
  ASSERT_EQ(Count(rows, "off"), 3u);
  for (const auto& row : rows) {
    if (row.event == "off") {
      EXPECT_EQ(row.cause, "command");
    }
  }
}

TEST(BandDriverSim, KilledSimulatorIsReportedAsDisappeared) {
  auto sim = StartSim("band_driver_sim_kill");
  band::Driver driver(ConfigFor(sim));
  driver.Set({255});
  ASSERT_TRUE(sim.process->Signal(SIGKILL));
  ASSERT_TRUE(sim.process->Wait(milliseconds(5000)).has_value());
  const auto start = steady_clock::now();
  try {
    driver.Heartbeat();
    FAIL() << "heartbeat to a killed band returned";
  } catch (const band::BandError& error) {
    EXPECT_EQ(error.kind(), band::BandError::Kind::kVanished) << error.what();
    EXPECT_NE(std::string(error.what()).find("disappeared"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find(sim.link), std::string::npos) << error.what();
  }
  EXPECT_LT(steady_clock::now() - start, milliseconds(1000));
  ::unlink(sim.link.c_str());  // SIGKILL left the simulator's link behind
}

TEST(BandDriverSim, DriverAndBandMustAgreeOnTactors) {
  auto sim = StartSim("band_driver_sim_count", {"--tactors", "2"});
  band::DriverConfig config = ConfigFor(sim);
  try {
    band::Driver driver(config);
    FAIL() << "a 2-tactor band was accepted as 3";
  } catch (const band::BandError& error) {
    EXPECT_EQ(error.kind(), band::BandError::Kind::kProtocol) << error.what();
  }
}

}  // namespace
}  // namespace tentacle::sim_band
