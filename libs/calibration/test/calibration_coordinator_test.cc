// Control's coordination of users, profiles and calibrations without a network: requests and
// envelope samples in, the published statuses, the log, the activations and the profile store
// out.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "alloc_counter.h"
#include "tentacle/calibration/calibration_coordinator.h"
#include "tentacle/config/text_config.h"

namespace tentacle::calibration {
namespace {

namespace fs = std::filesystem;

constexpr float kRest = 5.0F;
constexpr float kContraction = 100.0F;

config::CalibrationProfile Profile(const std::string& user, std::uint32_t channel) {
  config::CalibrationProfile p;
  p.set_user(user);
  p.set_channel(channel);
  p.set_date("2026-12-12T10:00:00Z");
  p.set_method(config::CalibrationProfile::MVC);
  p.set_rest_level(5.0);
  p.set_rest_spread(0.5);
  p.set_reference_level(105.0);
  p.set_reference_activation(1.0);
  p.set_sample_rate_hz(1000);
  return p;
}

Request Start(const std::string& user, std::uint32_t channel = 0) {
  Request r;
  r.command = Command::kStart;
  r.user = user;
  r.channel = channel;
  r.rest_duration_s = 1.0;
  r.contraction_duration_s = 1.0;
  r.date = "2026-12-17T20:00:00Z";
  return r;
}

Request Simple(Command command, const std::string& user = "") {
  Request r;
  r.command = command;
  r.user = user;
  return r;
}

std::string ReadFile(const fs::path& path) {
  std::ostringstream text;
  text << std::ifstream(path).rdbuf();
  return text.str();
}

class CoordinatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) /
           ("coordinator_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    store_ = std::make_unique<ProfileStore>(dir_);
  }

  CoordinatorConfig Config(std::vector<std::uint32_t> channels = {0}) const {
    CoordinatorConfig config;
    config.profile_dir = dir_;
    config.channels = std::move(channels);
    return config;
  }

  std::unique_ptr<CalibrationCoordinator> Make(CoordinatorConfig config) {
    return std::make_unique<CalibrationCoordinator>(
        std::move(config), [this](const CalibrationStatus& s) { published_.push_back(s); },
        [this](Severity, const std::string& text) { log_ += text + "\n"; });
  }

  // Feeds `seconds` of a constant envelope on `channel_count` channels, 1 kHz from now_s_.
  void Feed(CalibrationCoordinator& c, float envelope, double seconds,
            std::size_t channel_count = 2) {
    float values[16];
    bool saturated[16] = {};
    for (auto& v : values) v = envelope;
    for (int i = 0; i < static_cast<int>(seconds * 1000); ++i) {
      c.OnEnvelope(values, saturated, channel_count, now_s_, activation_);
      now_s_ += 0.001;
    }
  }

  // A full calibration of `user`'s `channel`: rest, then `contraction`.
  void Calibrate(CalibrationCoordinator& c, const std::string& user, std::uint32_t channel,
                 float contraction) {
    c.OnRequest(Start(user, channel));
    Feed(c, kRest, 1.0);
    Feed(c, contraction, 1.0);
  }

  fs::path dir_;
  std::unique_ptr<ProfileStore> store_;
  std::vector<CalibrationStatus> published_;
  std::string log_;
  double now_s_ = 100.0;
  float activation_[2] = {};
};

TEST_F(CoordinatorTest, StartRestContractionDoneStoresAndUsesTheProfile) {
  auto c = Make(Config());
  c->PublishStatus();
  ASSERT_EQ(published_.size(), 1u);
  EXPECT_EQ(published_[0].phase, Phase::kIdle);
  EXPECT_FALSE(published_[0].ready);
  EXPECT_FALSE(c->calibrated());

  c->OnRequest(Start("ada"));
  EXPECT_EQ(published_.back().phase, Phase::kRest);
  EXPECT_EQ(published_.back().user, "ada");
  EXPECT_TRUE(c->calibrating());
  Feed(*c, kRest, 1.0);
  EXPECT_EQ(c->calibrator().phase(), Phase::kContraction);
  EXPECT_NE(log_.find("rest level 5.0 (spread 0.00); now contract"), std::string::npos) << log_;
  EXPECT_EQ(activation_[0], 0.0F) << "no profile yet";
  Feed(*c, kContraction, 1.0);

  const CalibrationStatus& done = published_.back();
  EXPECT_EQ(done.phase, Phase::kDone);
  EXPECT_EQ(done.user, "ada");
  EXPECT_TRUE(done.ready);
  EXPECT_TRUE(done.reason.empty());
  EXPECT_DOUBLE_EQ(done.rest_level, 5.0);
  EXPECT_DOUBLE_EQ(done.reference_level, 100.0);
  EXPECT_FALSE(c->calibrating());
  EXPECT_TRUE(c->calibrated());
  EXPECT_TRUE(fs::exists(dir_ / "ada" / "channel0.txtpb"));
  EXPECT_EQ(ReadFile(dir_ / "active_user"), "ada\n");
  EXPECT_NE(log_.find("calibration of ada accepted: rest 5.0, reference 100.0; saved to"),
            std::string::npos)
      << log_;
  Feed(*c, kContraction, 0.001);
  EXPECT_FLOAT_EQ(activation_[0], 1.0F);
  Feed(*c, 52.5F, 0.001);
  EXPECT_FLOAT_EQ(activation_[0], 0.5F);
}

TEST_F(CoordinatorTest, StatusEveryPeriodDuringACalibrationOnly) {
  auto c = Make(Config());
  Feed(*c, kRest, 1.0);
  EXPECT_TRUE(published_.empty()) << "idle: nothing periodic";
  c->OnRequest(Start("ada"));
  published_.clear();
  Feed(*c, kRest, 0.5);
  EXPECT_GE(published_.size(), 5u);
  EXPECT_LE(published_.size(), 6u);
  EXPECT_GT(published_.back().phase_remaining_s, 0.0);
}

TEST_F(CoordinatorTest, RejectedCalibrationKeepsTheProfileInUse) {
  ASSERT_NO_THROW(store_->Save(Profile("ada", 0)));
  CoordinatorConfig config = Config();
  config.user = "ada";
  auto c = Make(config);
  ASSERT_TRUE(c->calibrated());
  Calibrate(*c, "bob", 0, kRest);  // no contraction
  EXPECT_EQ(published_.back().phase, Phase::kRejected);
  EXPECT_EQ(published_.back().user, "bob");
  EXPECT_FALSE(published_.back().reason.empty());
  EXPECT_FALSE(published_.back().ready);
  EXPECT_NE(log_.find("calibration rejected: "), std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "bob" / "channel0.txtpb"));
  EXPECT_TRUE(c->calibrated()) << "ada's profile stays in use";
  Feed(*c, 55.0F, 0.001);
  EXPECT_FLOAT_EQ(activation_[0], 0.5F);
}

TEST_F(CoordinatorTest, RefusedStartIsRejectedWithTheReasonOnce) {
  auto c = Make(Config());
  Request bad = Start("../x");
  c->OnRequest(bad);
  ASSERT_EQ(published_.size(), 1u);
  EXPECT_EQ(published_[0].phase, Phase::kRejected);
  EXPECT_NE(published_[0].reason.find("user"), std::string::npos) << published_[0].reason;
  EXPECT_NE(log_.find("calibration request refused: "), std::string::npos);
  c->PublishStatus();
  EXPECT_EQ(published_.back().phase, Phase::kIdle) << "the rejection is said once";
  EXPECT_FALSE(c->calibrating());
}

TEST_F(CoordinatorTest, LoadOfAStoredUser) {
  ASSERT_NO_THROW(store_->Save(Profile("ada", 0)));
  auto c = Make(Config());
  c->OnRequest(Simple(Command::kLoad, "ada"));
  ASSERT_EQ(published_.size(), 1u);
  EXPECT_EQ(published_[0].user, "ada");
  EXPECT_TRUE(published_[0].ready);
  EXPECT_TRUE(published_[0].reason.empty());
  EXPECT_TRUE(c->calibrated());
  EXPECT_EQ(ReadFile(dir_ / "active_user"), "ada\n");
  EXPECT_NE(log_.find("loaded the profile of ada for channel 0: rest 5.0, reference 105.0"),
            std::string::npos)
      << log_;
}

TEST_F(CoordinatorTest, LoadOfAUserWithoutProfileIsRefusedWithTheReason) {
  ASSERT_NO_THROW(store_->Save(Profile("ada", 0)));
  auto c = Make(Config());
  c->OnRequest(Simple(Command::kLoad, "ada"));
  c->OnRequest(Simple(Command::kLoad, "nobody"));
  const CalibrationStatus& s = published_.back();
  EXPECT_EQ(s.user, "nobody");
  EXPECT_FALSE(s.ready);
  EXPECT_EQ(s.reason.rfind("no usable profile of nobody for channel 0: ", 0), 0u) << s.reason;
  EXPECT_EQ(s.phase, Phase::kIdle);
  // The user recorded as in use and the stored profiles are unchanged; the refused user's
  // profile-less channel maps nothing, so EMG moves nothing until a usable LOAD.
  EXPECT_EQ(ReadFile(dir_ / "active_user"), "ada\n");
  EXPECT_FALSE(fs::exists(dir_ / "nobody"));
  EXPECT_FALSE(c->calibrated());
  Feed(*c, kContraction, 0.001);
  EXPECT_EQ(activation_[0], 0.0F);
}

TEST_F(CoordinatorTest, LoadDuringACalibrationIsRefusedAndTheCalibrationGoesOn) {
  ASSERT_NO_THROW(store_->Save(Profile("bob", 0)));
  auto c = Make(Config());
  c->OnRequest(Start("ada"));
  Feed(*c, kRest, 0.3);
  published_.clear();
  c->OnRequest(Simple(Command::kLoad, "bob"));
  ASSERT_EQ(published_.size(), 1u);
  EXPECT_EQ(published_[0].user, "bob");
  EXPECT_EQ(published_[0].reason, "refused: the calibration of ada is running");
  EXPECT_FALSE(published_[0].ready);
  EXPECT_TRUE(c->calibrating());
  Feed(*c, kRest, 0.7);
  Feed(*c, kContraction, 1.0);
  EXPECT_EQ(published_.back().phase, Phase::kDone);
  EXPECT_EQ(published_.back().user, "ada");
  EXPECT_TRUE(published_.back().reason.empty());
}

TEST_F(CoordinatorTest, ResumesTheUserLastInUseAtStart) {
  ASSERT_NO_THROW(store_->Save(Profile("ada", 0)));
  ASSERT_NO_THROW(store_->Save(Profile("bob", 0)));
  store_->RememberActiveUser("ada");
  auto resumed = Make(Config());
  EXPECT_TRUE(resumed->calibrated());
  EXPECT_NE(
      log_.find("resuming ada, the user last in use (" + (dir_ / "active_user").string() + ")"),
      std::string::npos)
      << log_;
  resumed->PublishStatus();
  EXPECT_EQ(published_.back().user, "ada");
  EXPECT_TRUE(published_.back().ready);

  CoordinatorConfig named = Config();
  named.user = "bob";  // a configured user comes first
  auto bob = Make(named);
  bob->PublishStatus();
  EXPECT_EQ(published_.back().user, "bob");
  EXPECT_EQ(ReadFile(dir_ / "active_user"), "bob\n");

  CoordinatorConfig no_resume = Config();
  no_resume.resume_last_user = false;
  auto fresh = Make(no_resume);
  EXPECT_FALSE(fresh->calibrated());
  fresh->OnRequest(Simple(Command::kLoad, "ada"));
  EXPECT_TRUE(published_.back().ready);
  EXPECT_EQ(ReadFile(dir_ / "active_user"), "bob\n") << "not recorded without resume_last_user";
}

TEST_F(CoordinatorTest, ReadyOnlyWhenEveryChannelHasAProfileOfTheSameUser) {
  ASSERT_NO_THROW(store_->Save(Profile("ada", 0)));
  auto c = Make(Config({0, 1}));
  c->OnRequest(Simple(Command::kLoad, "ada"));
  EXPECT_FALSE(published_.back().ready);
  EXPECT_EQ(published_.back().reason.rfind("no usable profile of ada for channel 1: ", 0), 0u)
      << published_.back().reason;
  EXPECT_FALSE(c->calibrated());
  Feed(*c, kContraction, 0.001);
  EXPECT_FLOAT_EQ(activation_[0], 0.95F) << "channel 0 has ada's profile";
  EXPECT_EQ(activation_[1], 0.0F);

  Calibrate(*c, "bob", 1, kContraction);  // another user's channel 1
  EXPECT_EQ(published_.back().phase, Phase::kDone);
  EXPECT_FALSE(published_.back().ready) << "ada's channel 0 and bob's channel 1";
  EXPECT_TRUE(c->calibrated());

  Calibrate(*c, "ada", 1, kContraction);
  EXPECT_EQ(published_.back().phase, Phase::kDone);
  EXPECT_TRUE(published_.back().ready);
  EXPECT_EQ(ReadFile(dir_ / "active_user"), "ada\n");
}

TEST_F(CoordinatorTest, CalibrationOfAChannelControlDoesNotUse) {
  auto c = Make(Config({0}));
  // Stored for later (a config that uses channel 1), not used now: not ready.
  Calibrate(*c, "ada", 1, kContraction);
  EXPECT_EQ(published_.back().phase, Phase::kDone);
  EXPECT_EQ(published_.back().channel, 1u);
  EXPECT_FALSE(published_.back().ready);
  EXPECT_TRUE(fs::exists(dir_ / "ada" / "channel1.txtpb"));
  EXPECT_FALSE(c->calibrated());
  // A channel the envelope does not carry gets no samples: the calibration waits in its rest
  // phase (tentaclectl gives up; a CANCEL ends it).
  c->OnRequest(Start("ada", 5));
  Feed(*c, kRest, 2.0, /*channel_count=*/2);
  EXPECT_EQ(c->calibrator().phase(), Phase::kRest);
  c->OnRequest(Simple(Command::kCancel));
  EXPECT_EQ(published_.back().phase, Phase::kIdle);
}

TEST_F(CoordinatorTest, CancelKeepsTheProfileInUse) {
  ASSERT_NO_THROW(store_->Save(Profile("ada", 0)));
  CoordinatorConfig config = Config();
  config.user = "ada";
  auto c = Make(config);
  c->OnRequest(Start("bob"));
  Feed(*c, kRest, 0.5);
  EXPECT_TRUE(c->calibrating());
  c->OnRequest(Simple(Command::kCancel));
  EXPECT_EQ(published_.back().phase, Phase::kIdle);
  EXPECT_FALSE(c->calibrating());
  EXPECT_TRUE(c->calibrated());
  EXPECT_NE(log_.find("calibration cancelled; the previous profile stays in use"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(dir_ / "bob"));
}

TEST_F(CoordinatorTest, NextPhaseStartsAWaitingContraction) {
  CoordinatorConfig config = Config();
  config.calibrator.wait_for_next_phase = true;
  auto c = Make(config);
  c->OnRequest(Start("ada"));
  Feed(*c, kRest, 1.5);
  EXPECT_EQ(c->calibrator().phase(), Phase::kRest);
  EXPECT_TRUE(c->calibrator().waiting_for_next_phase());
  c->OnRequest(Simple(Command::kNextPhase));
  EXPECT_EQ(c->calibrator().phase(), Phase::kContraction);
  Feed(*c, kContraction, 1.0);
  EXPECT_EQ(published_.back().phase, Phase::kDone);
}

TEST_F(CoordinatorTest, AProfileThatCannotBeStoredIsARejection) {
  fs::create_directories(dir_.parent_path());
  std::ofstream(dir_.string()) << "a file where the store's directory should be";
  auto c = Make(Config());
  Calibrate(*c, "ada", 0, kContraction);
  EXPECT_EQ(published_.back().phase, Phase::kRejected);
  EXPECT_EQ(published_.back().reason.rfind("the profile could not be stored: ", 0), 0u)
      << published_.back().reason;
  EXPECT_FALSE(c->calibrated());
  fs::remove(dir_);
}

TEST_F(CoordinatorTest, EnvelopePathAllocatesNothing) {
  ASSERT_GT(testing::AllocationsOfAProbe(), 0u);
  ASSERT_NO_THROW(store_->Save(Profile("ada", 0)));
  CoordinatorConfig config = Config();
  config.user = "ada";
  int statuses = 0;
  CalibrationCoordinator c(
      config, [&](const CalibrationStatus&) { ++statuses; }, [](Severity, const std::string&) {});
  float values[16] = {50.0F};
  bool saturated[16] = {};
  float activation[2];
  {
    testing::AllocationCounter counter;
    for (int i = 0; i < 1000; ++i) c.OnEnvelope(values, saturated, 1, i * 0.001, activation);
    EXPECT_EQ(counter.count(), 0u) << "driving";
  }
  c.OnRequest(Start("ada"));
  for (int i = 0; i < 300; ++i) c.OnEnvelope(values, saturated, 1, 1.0 + i * 0.001, activation);
  const int before = statuses;
  {
    testing::AllocationCounter counter;
    // Inside the rest phase, periodic statuses included (not its end).
    for (int i = 300; i < 900; ++i) {
      c.OnEnvelope(values, saturated, 1, 1.0 + i * 0.001, activation);
    }
    EXPECT_EQ(counter.count(), 0u) << "calibrating";
  }
  EXPECT_GE(statuses - before, 5);
}

TEST(CoordinatorConfig, FromSettings) {
  config::ControlServiceConfig settings;
  settings.set_profile_dir("/tmp/x");
  CoordinatorConfig one = CoordinatorConfigFromSettings(settings, 1);
  EXPECT_EQ(one.channels, (std::vector<std::uint32_t>{0}));
  EXPECT_TRUE(one.resume_last_user);
  EXPECT_DOUBLE_EQ(one.state_period_s, 0.1);
  EXPECT_EQ(one.profile_dir, fs::path("/tmp/x"));
  EXPECT_EQ(CoordinatorConfigFromSettings(settings, 2).channels,
            (std::vector<std::uint32_t>{0, 1}));
  settings.add_channels(3);
  EXPECT_EQ(CoordinatorConfigFromSettings(settings, 1).channels, (std::vector<std::uint32_t>{3}));
  try {
    CoordinatorConfigFromSettings(settings, 2);
    ADD_FAILURE() << "one channel for two inputs";
  } catch (const config::ConfigError& error) {
    EXPECT_STREQ(error.what(), "channels: 2 channel(s) needed for the velocity_law mode");
  }
}

TEST(CoordinatorConfig, ProfileDirFromTheEnvironment) {
  ::setenv("TENTACLE_COORDINATOR_TEST_DIR", "/run/t", 1);
  ::unsetenv("TENTACLE_COORDINATOR_TEST_UNSET");
  EXPECT_EQ(ExpandEnvironment("${TENTACLE_COORDINATOR_TEST_DIR}/profiles", "profile_dir"),
            "/run/t/profiles");
  EXPECT_EQ(ExpandEnvironment("/plain", "profile_dir"), "/plain");
  try {
    ExpandEnvironment("${TENTACLE_COORDINATOR_TEST_UNSET}/p", "profile_dir");
    ADD_FAILURE() << "unset variable";
  } catch (const config::ConfigError& error) {
    EXPECT_STREQ(error.what(), "profile_dir: ${TENTACLE_COORDINATOR_TEST_UNSET} is not set");
  }
  EXPECT_THROW(ExpandEnvironment("${HOME", "profile_dir"), config::ConfigError);
}

}  // namespace
}  // namespace tentacle::calibration
