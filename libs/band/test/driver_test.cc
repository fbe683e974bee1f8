// The host driver against an in-process band on a pty (fake_band.h): open and query, acked sets,
// heartbeats, all off on destruction, and every error it must name: no device, a silent band, a
// refused command, a band with other tactors, damaged and stale replies.
#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "fake_band.h"
#include "tentacle/band/driver.h"

namespace tentacle::band {
namespace {

using std::chrono::milliseconds;
using std::chrono::steady_clock;
using testing::FakeBand;

DriverConfig ConfigFor(const FakeBand& band) {
  DriverConfig config;
  config.device = band.device();
  return config;
}

template <typename F>
BandError ExpectBandError(F&& f) {
  try {
    f();
  } catch (const BandError& error) {
    return error;
  }
  ADD_FAILURE() << "no BandError";
  return BandError(BandError::Kind::kOpen, "none");
}

TEST(BandDriver, OpensQueriesAndStartsAllOff) {
  FakeBand band;
  Driver driver(ConfigFor(band));
  EXPECT_EQ(driver.info().tactor_count, 3u);
  EXPECT_EQ(driver.info().heartbeat_timeout_ms, 200);
  EXPECT_EQ(driver.info().protocol_version, 1);
  EXPECT_EQ(driver.heartbeat_interval(), milliseconds(50));
  EXPECT_EQ(driver.state().tactor_count, 3u);
  EXPECT_EQ(band.commands(), 2u);  // query + all off
}

TEST(BandDriver, SetReturnsWhatTheBandAcknowledged) {
  FakeBand band;
  Driver driver(ConfigFor(band));
  const BandState& state = driver.Set({10, 20});
  EXPECT_EQ(state.intensity[0], 10);
  EXPECT_EQ(state.intensity[1], 20);
  EXPECT_EQ(state.intensity[2], 0);
  EXPECT_GT(state.ack_realtime_ns, 0);
  EXPECT_EQ(band.intensity(), (std::vector<std::uint8_t>{10, 20, 0}));
  EXPECT_THROW(driver.Set({1, 2, 3, 4}), std::invalid_argument);
}

TEST(BandDriver, HeartbeatIfDueWaitsForTheInterval) {
  FakeBand band;
  Driver driver(ConfigFor(band));
  driver.Set({255});
  EXPECT_FALSE(driver.HeartbeatIfDue());
  std::this_thread::sleep_for(driver.heartbeat_interval());
  EXPECT_TRUE(driver.HeartbeatIfDue());
  // Heartbeats at the interval keep the tactor on for several timeouts.
  const auto until = steady_clock::now() + milliseconds(600);
  while (steady_clock::now() < until) {
    driver.HeartbeatIfDue();
    std::this_thread::sleep_for(milliseconds(5));
  }
  EXPECT_EQ(band.intensity()[0], 255);
  EXPECT_EQ(driver.state().timeouts, 0);
}

TEST(BandDriver, DestructionTurnsEverythingOff) {
  FakeBand band;
  {
    Driver driver(ConfigFor(band));
    driver.Set({255, 255, 255});
    EXPECT_EQ(band.intensity(), (std::vector<std::uint8_t>{255, 255, 255}));
  }
  EXPECT_EQ(band.intensity(), (std::vector<std::uint8_t>{0, 0, 0}));
}

TEST(BandDriver, StoppedDriverRefusesCommands) {
  FakeBand band;
  Driver driver(ConfigFor(band));
  driver.Stop();
  driver.Stop();  // idempotent
  EXPECT_FALSE(driver.is_open());
  EXPECT_EQ(ExpectBandError([&] { driver.Heartbeat(); }).kind(), BandError::Kind::kOpen);
}

TEST(BandDriver, MissingDeviceIsAnOpenErrorNamingIt) {
  DriverConfig config;
  config.device = ::testing::TempDir() + "/no-such-band";
  const BandError error = ExpectBandError([&] { Driver driver(config); });
  EXPECT_EQ(error.kind(), BandError::Kind::kOpen);
  EXPECT_NE(std::string(error.what()).find("no-such-band"), std::string::npos) << error.what();
}

TEST(BandDriver, SilentBandIsAnErrorAfterTheAttempts) {
  FakeBand band;
  band.set_silent(true);
  DriverConfig config = ConfigFor(band);
  config.ack_timeout_ms = 30;
  config.attempts = 3;
  config.open_timeout_ms = 0;
  const auto start = steady_clock::now();
  const BandError error = ExpectBandError([&] { Driver driver(config); });
  const auto elapsed = steady_clock::now() - start;
  EXPECT_EQ(error.kind(), BandError::Kind::kSilent);
  EXPECT_NE(std::string(error.what()).find("silent"), std::string::npos) << error.what();
  EXPECT_NE(std::string(error.what()).find("3 sends"), std::string::npos) << error.what();
  EXPECT_GE(elapsed, milliseconds(85));
  EXPECT_LT(elapsed, milliseconds(1000));
}

TEST(BandDriver, OpeningWaitsForABandThatIsStillBooting) {
  FakeBand band;
  band.set_silent(true);  // an Uno in its bootloader after the port opened
  std::thread boot([&band] {
    std::this_thread::sleep_for(milliseconds(300));
    band.set_silent(false);
  });
  DriverConfig config = ConfigFor(band);
  config.open_timeout_ms = 2000;
  Driver driver(config);
  boot.join();
  EXPECT_EQ(driver.info().tactor_count, 3u);
  EXPECT_GE(driver.counters().resends, 4u);
}

TEST(BandDriver, OtherTactorCountIsAProtocolError) {
  FakeBand band(4);
  const BandError error = ExpectBandError([&] { Driver driver(ConfigFor(band)); });
  EXPECT_EQ(error.kind(), BandError::Kind::kProtocol);
  EXPECT_NE(std::string(error.what()).find("has 4 tactors, configured 3"), std::string::npos)
      << error.what();
  DriverConfig any = ConfigFor(band);
  any.tactor_count = 0;  // take what the band has
  Driver driver(any);
  EXPECT_EQ(driver.info().tactor_count, 4u);
}

TEST(BandDriver, RefusedCommandIsRejectedWithTheReason) {
  FakeBand band;
  Driver driver(ConfigFor(band));
  driver.Set({50});
  band.RefuseNextSet();
  const BandError error = ExpectBandError([&] { driver.Set({60}); });
  EXPECT_EQ(error.kind(), BandError::Kind::kRejected);
  EXPECT_NE(std::string(error.what()).find("out of range"), std::string::npos) << error.what();
  EXPECT_EQ(band.intensity()[0], 50);  // the refused set changed nothing
  EXPECT_EQ(driver.Set({70}).intensity[0], 70);
}

TEST(BandDriver, DamagedAckIsResentWithANewSeq) {
  FakeBand band;
  Driver driver(ConfigFor(band));
  band.CorruptNextReplies(1);
  const std::uint16_t seq_before = driver.state().seq;
  const BandState& state = driver.Set({99});
  EXPECT_EQ(state.intensity[0], 99);
  EXPECT_EQ(driver.counters().resends, 1u);
  EXPECT_GE(driver.counters().dropped_frames, 1u);
  EXPECT_EQ(state.seq, seq_before + 2);  // the first send's seq was never acknowledged
}

TEST(BandDriver, StaleAndUnsolicitedFramesAreIgnored) {
  FakeBand band;
  Driver driver(ConfigFor(band));
  // An ack of a seq never sent, garbage, and a damaged line, waiting before the next command.
  band.SendRaw("$A,999,0,1,1,1*0000\r\nxx$A,999,0,1,1,1*");
  Frame stale;
  const std::uint8_t pattern[] = {1, 1, 1};
  ASSERT_TRUE(Encode(MakeAck(999, 0, pattern, 3), stale));
  band.SendRaw(std::string(stale.text()));
  std::this_thread::sleep_for(milliseconds(20));
  EXPECT_EQ(driver.Set({5}).intensity[0], 5);
  EXPECT_EQ(driver.counters().stale_replies, 1u);
  EXPECT_GE(driver.counters().dropped_frames, 2u);  // bad checksum, truncated
  EXPECT_EQ(driver.counters().resends, 0u);
}

TEST(BandDriver, VanishedBandIsNamedAndNeverHangs) {
  FakeBand band;
  Driver driver(ConfigFor(band));
  driver.Set({255});
  band.Vanish();
  const auto start = steady_clock::now();
  const BandError error = ExpectBandError([&] { driver.Heartbeat(); });
  EXPECT_EQ(error.kind(), BandError::Kind::kVanished);
  EXPECT_NE(std::string(error.what()).find("disappeared"), std::string::npos) << error.what();
  EXPECT_LT(steady_clock::now() - start, milliseconds(1000));
  EXPECT_FALSE(driver.is_open());
}

}  // namespace
}  // namespace tentacle::band
