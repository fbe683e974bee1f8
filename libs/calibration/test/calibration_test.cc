// Unit tests of the calibration: robust levels, rejection reasons, RVC, the activation map and
// the profile store. Synthetic envelopes from a seeded generator.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "expect_invalid.h"
#include "tentacle/calibration/activation_map.h"
#include "tentacle/calibration/calibrator.h"
#include "tentacle/calibration/calibrator_settings.h"
#include "tentacle/calibration/profile_store.h"
#include "tentacle/calibration/robust_stats.h"
#include "tentacle/config/text_config.h"

namespace tentacle::calibration {
namespace {

using tentacle::config::CalibrationProfile;
using tentacle::config::ConfigError;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr double kRateHz = 1000.0;

// Test config: 1 kHz, 0.5 s settle, default quantiles and margins.
CalibratorConfig TestConfig() {
  CalibratorConfig config;
  config.sample_rate_hz = kRateHz;
  config.max_phase_duration_s = 10.0;
  return config;
}

CalibrationSession TestSession(Method method = Method::kMvc) {
  CalibrationSession session;
  session.user = "ada";
  session.channel = 1;
  session.method = method;
  session.rest_duration_s = 2.0;
  session.contraction_duration_s = 3.0;
  session.date = "2026-12-12T10:00:00Z";
  return session;
}

// Feeds `count` samples; `sample(i)` gives the envelope of the i-th.
void Feed(
    Calibrator& calibrator, int count, const std::function<float(int)>& sample,
    const std::function<bool(int)>& saturated = [](int) { return false; }) {
  for (int i = 0; i < count; ++i) calibrator.Add(sample(i), saturated(i));
}

int Samples(double duration_s) { return static_cast<int>(std::lround(duration_s * kRateHz)); }

// Gaussian envelope around `level` with standard deviation `sigma`, from a seeded generator.
class Noise {
 public:
  explicit Noise(unsigned seed) : engine_(seed) {}
  float operator()(float level, float sigma) { return level + sigma * normal_(engine_); }

 private:
  std::mt19937 engine_;
  std::normal_distribution<float> normal_{0.0f, 1.0f};
};

// A full MVC run: rest ~ N(5, 0.5), contraction ramps for the settle time then ~ N(100, 5).
// `rest_spike_at` / `mvc_spike_at` put one 5000-count artefact at that sample (-1: none).
Calibrator RunMvc(int rest_spike_at = -1, int mvc_spike_at = -1) {
  Calibrator calibrator(TestConfig());
  calibrator.Start(TestSession());
  Noise noise(42);
  Feed(calibrator, Samples(2.0),
       [&](int i) { return i == rest_spike_at ? 5000.0f : std::max(0.0f, noise(5.0f, 0.5f)); });
  EXPECT_EQ(calibrator.phase(), Phase::kContraction);
  Feed(calibrator, Samples(3.0), [&](int i) {
    if (i == mvc_spike_at) return 5000.0f;
    if (i < Samples(0.5)) return 5.0f + 95.0f * static_cast<float>(i) / 500.0f;  // ramp up
    return noise(100.0f, 5.0f);
  });
  return calibrator;
}

TEST(RobustStats, QuantileAndMadOnKnownSets) {
  std::vector<float> values;
  for (int i = 100; i >= 1; --i) values.push_back(static_cast<float>(i));
  EXPECT_FLOAT_EQ(QuantileInPlace(values.data(), values.data() + values.size(), 0.95), 95.0f);
  EXPECT_FLOAT_EQ(QuantileInPlace(values.data(), values.data() + values.size(), 0.5), 50.0f);
  EXPECT_FLOAT_EQ(QuantileInPlace(values.data(), values.data() + values.size(), 1.0), 100.0f);
  EXPECT_FLOAT_EQ(QuantileInPlace(values.data(), values.data() + values.size(), 0.0), 1.0f);
  EXPECT_TRUE(std::isnan(QuantileInPlace(values.data(), values.data(), 0.5)));
  // |x - 3| of {1, 2, 3, 4, 100} is {2, 1, 0, 1, 97}: median 1, scaled 1.4826.
  std::vector<float> mad = {1.0f, 2.0f, 3.0f, 4.0f, 100.0f};
  EXPECT_NEAR(ScaledMadInPlace(mad.data(), mad.data() + mad.size(), 3.0f), 1.4826f, 1e-5f);
}

TEST(Calibrator, MvcGivesMedianRestAndHighQuantileReference) {
  Calibrator calibrator = RunMvc();
  ASSERT_EQ(calibrator.phase(), Phase::kDone) << calibrator.rejection_reason();
  const CalibrationLevels& levels = calibrator.levels();
  EXPECT_NEAR(levels.rest_level, 5.0, 0.1);
  EXPECT_NEAR(levels.rest_spread, 0.5, 0.1);  // scaled MAD estimates sigma
  // 95th percentile of N(100, 5) is 100 + 1.645 * 5 = 108.2.
  EXPECT_NEAR(levels.reference_level, 108.2, 1.0);
  EXPECT_DOUBLE_EQ(levels.required_margin, 10.0);  // max(10 * 0.5, 10)
  EXPECT_TRUE(calibrator.rejection_reason().empty());
}

TEST(Calibrator, SingleSpikeDuringMvcDoesNotBecomeTheReference) {
  const double clean = RunMvc().levels().reference_level;
  Calibrator spiked = RunMvc(-1, 2000);
  ASSERT_EQ(spiked.phase(), Phase::kDone);
  // A peak detector would report 5000; one sample moves the 95th percentile by one rank at most.
  EXPECT_NEAR(spiked.levels().reference_level, clean, 0.5);
  EXPECT_LT(spiked.levels().reference_level, 120.0);
}

TEST(Calibrator, SingleSpikeAtRestMovesNeitherLevelNorSpread) {
  Calibrator clean = RunMvc();
  Calibrator spiked = RunMvc(1200, -1);
  ASSERT_EQ(spiked.phase(), Phase::kDone);
  EXPECT_NEAR(spiked.levels().rest_level, clean.levels().rest_level, 0.01);
  EXPECT_NEAR(spiked.levels().rest_spread, clean.levels().rest_spread, 0.01);
}

TEST(Calibrator, SettleTimeIsDiscarded) {
  Calibrator calibrator(TestConfig());
  calibrator.Start(TestSession());
  // The user is still moving for the first 0.5 s of the rest phase.
  Feed(calibrator, Samples(2.0), [](int i) { return i < 500 ? 80.0f : 5.0f; });
  Feed(calibrator, Samples(3.0), [](int) { return 50.0f; });
  ASSERT_EQ(calibrator.phase(), Phase::kDone) << calibrator.rejection_reason();
  EXPECT_DOUBLE_EQ(calibrator.levels().rest_level, 5.0);
  EXPECT_DOUBLE_EQ(calibrator.levels().rest_spread, 0.0);
}

TEST(Calibrator, PhaseMachineFollowsTheDurations) {
  Calibrator calibrator(TestConfig());
  EXPECT_EQ(calibrator.phase(), Phase::kIdle);
  calibrator.Add(5.0f);  // ignored while idle
  EXPECT_EQ(calibrator.phase(), Phase::kIdle);
  EXPECT_DOUBLE_EQ(calibrator.phase_remaining_s(), 0.0);
  EXPECT_THROW(calibrator.Profile(), std::logic_error);

  calibrator.Start(TestSession());
  EXPECT_EQ(calibrator.phase(), Phase::kRest);
  EXPECT_DOUBLE_EQ(calibrator.phase_remaining_s(), 2.0);
  Feed(calibrator, Samples(2.0) - 1, [](int) { return 5.0f; });
  EXPECT_EQ(calibrator.phase(), Phase::kRest);
  EXPECT_NEAR(calibrator.phase_remaining_s(), 0.001, 1e-9);
  calibrator.Add(5.0f);
  EXPECT_EQ(calibrator.phase(), Phase::kContraction);
  EXPECT_DOUBLE_EQ(calibrator.phase_remaining_s(), 3.0);
  Feed(calibrator, Samples(3.0) - 1, [](int) { return 60.0f; });
  EXPECT_EQ(calibrator.phase(), Phase::kContraction);
  calibrator.Add(60.0f);
  EXPECT_EQ(calibrator.phase(), Phase::kDone);
  EXPECT_DOUBLE_EQ(calibrator.levels().reference_level, 60.0);
  calibrator.Add(kNaN);  // ignored once done
  EXPECT_EQ(calibrator.phase(), Phase::kDone);

  // A new Start abandons the result; Cancel returns to idle.
  calibrator.Start(TestSession());
  EXPECT_EQ(calibrator.phase(), Phase::kRest);
  calibrator.Cancel();
  EXPECT_EQ(calibrator.phase(), Phase::kIdle);
}

TEST(Calibrator, WaitsForNextPhaseWhenConfigured) {
  CalibratorConfig config = TestConfig();
  config.wait_for_next_phase = true;
  Calibrator calibrator(config);
  EXPECT_FALSE(calibrator.NextPhase());
  calibrator.Start(TestSession());
  EXPECT_FALSE(calibrator.NextPhase());  // rest not complete yet
  Feed(calibrator, Samples(2.0), [](int) { return 5.0f; });
  EXPECT_EQ(calibrator.phase(), Phase::kRest);
  EXPECT_TRUE(calibrator.waiting_for_next_phase());
  EXPECT_DOUBLE_EQ(calibrator.phase_remaining_s(), 0.0);
  Feed(calibrator, 5000, [](int) { return 500.0f; });  // ignored while waiting
  EXPECT_EQ(calibrator.phase(), Phase::kRest);
  EXPECT_TRUE(calibrator.NextPhase());
  EXPECT_EQ(calibrator.phase(), Phase::kContraction);
  Feed(calibrator, Samples(3.0), [](int) { return 40.0f; });
  ASSERT_EQ(calibrator.phase(), Phase::kDone);
  EXPECT_DOUBLE_EQ(calibrator.levels().rest_level, 5.0);
  EXPECT_DOUBLE_EQ(calibrator.levels().reference_level, 40.0);
}

TEST(CalibratorRejection, MvcTooCloseToRest) {
  Calibrator calibrator(TestConfig());
  calibrator.Start(TestSession());
  Feed(calibrator, Samples(2.0), [](int) { return 5.0f; });
  Feed(calibrator, Samples(3.0), [](int) { return 6.1f; });
  ASSERT_EQ(calibrator.phase(), Phase::kRejected);
  const std::string reason(calibrator.rejection_reason());
  EXPECT_NE(reason.find("MVC level 6.1 does not clear rest 5.0 by the required margin 10.0"),
            std::string::npos)
      << reason;
  EXPECT_THROW(calibrator.Profile(), std::logic_error);
}

TEST(CalibratorRejection, MarginGrowsWithTheRestSpread) {
  Calibrator calibrator(TestConfig());
  calibrator.Start(TestSession());
  Noise noise(7);
  // Rest noise sigma 3: the margin is 10 * 3 = 30, so a reference 20 above rest is not enough.
  Feed(calibrator, Samples(2.0), [&](int) { return noise(50.0f, 3.0f); });
  Feed(calibrator, Samples(3.0), [](int) { return 70.0f; });
  ASSERT_EQ(calibrator.phase(), Phase::kRejected);
  EXPECT_NEAR(calibrator.levels().required_margin, 30.0, 3.0);
  EXPECT_NE(std::string(calibrator.rejection_reason()).find("does not clear rest"),
            std::string::npos);

  // The same rest with a reference 60 above it passes.
  calibrator.Start(TestSession());
  Feed(calibrator, Samples(2.0), [&](int) { return noise(50.0f, 3.0f); });
  Feed(calibrator, Samples(3.0), [](int) { return 110.0f; });
  EXPECT_EQ(calibrator.phase(), Phase::kDone) << calibrator.rejection_reason();
}

TEST(CalibratorRejection, SaturatedContraction) {
  Calibrator calibrator(TestConfig());
  calibrator.Start(TestSession());
  Feed(calibrator, Samples(2.0), [](int) { return 5.0f; });
  // 5 % of the kept contraction samples at the rail (every 20th after the settle time).
  Feed(
      calibrator, Samples(3.0), [](int) { return 300.0f; },
      [](int i) { return i >= 500 && i % 20 == 0; });
  ASSERT_EQ(calibrator.phase(), Phase::kRejected);
  const std::string reason(calibrator.rejection_reason());
  EXPECT_NE(reason.find("MVC phase: 5.0 % of raw samples at the ADC rail (limit 1.0 %)"),
            std::string::npos)
      << reason;
  EXPECT_NEAR(calibrator.levels().contraction_saturated_fraction, 0.05, 1e-9);
}

TEST(CalibratorRejection, FewSaturatedSamplesAreTolerated) {
  Calibrator calibrator(TestConfig());
  calibrator.Start(TestSession());
  Feed(calibrator, Samples(2.0), [](int) { return 5.0f; });
  Feed(  // 0.4 %: under the 1 % limit
      calibrator, Samples(3.0), [](int) { return 300.0f; },
      [](int i) { return i >= 500 && i % 250 == 0; });
  EXPECT_EQ(calibrator.phase(), Phase::kDone) << calibrator.rejection_reason();
  EXPECT_NEAR(calibrator.Profile().saturated_fraction(), 0.004, 1e-9);
}

TEST(CalibratorRejection, SaturatedRestEndsTheCalibrationEarly) {
  Calibrator calibrator(TestConfig());
  calibrator.Start(TestSession());
  Feed(
      calibrator, Samples(2.0), [](int) { return 5.0f; }, [](int i) { return i % 10 == 0; });
  ASSERT_EQ(calibrator.phase(), Phase::kRejected);
  EXPECT_NE(std::string(calibrator.rejection_reason()).find("rest phase: 10.0 %"),
            std::string::npos)
      << calibrator.rejection_reason();
}

TEST(CalibratorRejection, NaNRejectsAtOnce) {
  Calibrator calibrator(TestConfig());
  calibrator.Start(TestSession());
  Feed(calibrator, 1234, [](int) { return 5.0f; });
  calibrator.Add(kNaN);
  ASSERT_EQ(calibrator.phase(), Phase::kRejected);
  const std::string reason(calibrator.rejection_reason());
  EXPECT_NE(reason.find("rest phase: envelope sample at 1.234 s is NaN"), std::string::npos)
      << reason;
  // Later samples do not revive it.
  Feed(calibrator, 10000, [](int) { return 5.0f; });
  EXPECT_EQ(calibrator.phase(), Phase::kRejected);

  calibrator.Start(TestSession());
  Feed(calibrator, Samples(2.0), [](int) { return 5.0f; });
  Feed(calibrator, 100, [](int) { return 80.0f; });
  calibrator.Add(kInf);
  ASSERT_EQ(calibrator.phase(), Phase::kRejected);
  EXPECT_NE(std::string(calibrator.rejection_reason()).find("contraction phase"),
            std::string::npos);
  EXPECT_NE(std::string(calibrator.rejection_reason()).find("infinite"), std::string::npos);
}

TEST(Calibrator, RvcReferenceIsTheMedianAndMapsToItsActivation) {
  Calibrator calibrator(TestConfig());
  CalibrationSession session = TestSession(Method::kRvc);
  session.reference_activation = 0.5;
  calibrator.Start(session);
  Feed(calibrator, Samples(2.0), [](int) { return 5.0f; });
  // A held submaximal contraction at 45 with brief bursts to 200 in 20 % of the samples:
  // the median ignores them (the MVC quantile would not).
  Feed(calibrator, Samples(3.0), [](int i) { return i % 5 == 0 ? 200.0f : 45.0f; });
  ASSERT_EQ(calibrator.phase(), Phase::kDone) << calibrator.rejection_reason();
  EXPECT_DOUBLE_EQ(calibrator.levels().reference_level, 45.0);

  const CalibrationProfile profile = calibrator.Profile();
  EXPECT_EQ(profile.method(), CalibrationProfile::RVC);
  EXPECT_DOUBLE_EQ(profile.reference_activation(), 0.5);
  EXPECT_DOUBLE_EQ(profile.reference_quantile(), 0.5);
  const ActivationMap map = ActivationMap::FromProfile(profile);
  EXPECT_FLOAT_EQ(map.Map(5.0f), 0.0f);
  EXPECT_FLOAT_EQ(map.Map(25.0f), 0.25f);
  EXPECT_FLOAT_EQ(map.Map(45.0f), 0.5f);  // the reference maps to reference_activation
  EXPECT_FLOAT_EQ(map.Map(85.0f), 1.0f);
  EXPECT_FLOAT_EQ(map.Map(500.0f), 1.0f);  // clamped
}

TEST(Calibrator, RvcMarginUsesTheSameRule) {
  Calibrator calibrator(TestConfig());
  CalibrationSession session = TestSession(Method::kRvc);
  session.reference_activation = 0.4;
  calibrator.Start(session);
  Feed(calibrator, Samples(2.0), [](int) { return 5.0f; });
  Feed(calibrator, Samples(3.0), [](int) { return 12.0f; });
  ASSERT_EQ(calibrator.phase(), Phase::kRejected);
  EXPECT_NE(std::string(calibrator.rejection_reason())
                .find("RVC level 12.0 does not clear rest 5.0 by the required margin 10.0"),
            std::string::npos)
      << calibrator.rejection_reason();
}

TEST(Calibrator, ProfileRecordsTheSession) {
  Calibrator calibrator = RunMvc();
  ASSERT_EQ(calibrator.phase(), Phase::kDone);
  const CalibrationProfile profile = calibrator.Profile();
  EXPECT_EQ(profile.user(), "ada");
  EXPECT_EQ(profile.date(), "2026-12-12T10:00:00Z");
  EXPECT_EQ(profile.channel(), 1u);
  EXPECT_EQ(profile.method(), CalibrationProfile::MVC);
  EXPECT_DOUBLE_EQ(profile.rest_level(), calibrator.levels().rest_level);
  EXPECT_DOUBLE_EQ(profile.rest_spread(), calibrator.levels().rest_spread);
  EXPECT_DOUBLE_EQ(profile.reference_level(), calibrator.levels().reference_level);
  EXPECT_DOUBLE_EQ(profile.reference_activation(), 1.0);
  EXPECT_DOUBLE_EQ(profile.sample_rate_hz(), kRateHz);
  EXPECT_DOUBLE_EQ(profile.rest_duration_s(), 2.0);
  EXPECT_DOUBLE_EQ(profile.contraction_duration_s(), 3.0);
  EXPECT_DOUBLE_EQ(profile.reference_quantile(), 0.95);
  EXPECT_NO_THROW(ActivationMap::FromProfile(profile));
}

TEST(Calibrator, MvcAlwaysRecordsReferenceActivationOne) {
  Calibrator calibrator(TestConfig());
  CalibrationSession session = TestSession();
  session.reference_activation = 0.3;  // meaningless for MVC
  calibrator.Start(session);
  Feed(calibrator, Samples(2.0), [](int) { return 5.0f; });
  Feed(calibrator, Samples(3.0), [](int) { return 100.0f; });
  ASSERT_EQ(calibrator.phase(), Phase::kDone);
  EXPECT_DOUBLE_EQ(calibrator.Profile().reference_activation(), 1.0);
}

using tentacle::testing::ExpectInvalid;

TEST(Calibrator, BadConfigNamesTheField) {
  const auto with = [](const std::function<void(CalibratorConfig&)>& change) {
    return [change] {
      CalibratorConfig config = TestConfig();
      change(config);
      Calibrator calibrator(config);
    };
  };
  EXPECT_TRUE(TestConfig().Validate().empty());
  ExpectInvalid(with([](CalibratorConfig& c) { c.sample_rate_hz = 0.0; }), "sample_rate_hz");
  ExpectInvalid(with([](CalibratorConfig& c) { c.sample_rate_hz = kNaN; }), "sample_rate_hz");
  ExpectInvalid(with([](CalibratorConfig& c) { c.max_phase_duration_s = -1.0; }),
                "max_phase_duration_s");
  ExpectInvalid(with([](CalibratorConfig& c) { c.max_phase_duration_s = 1e9; }),
                "max_phase_duration_s");
  ExpectInvalid(with([](CalibratorConfig& c) { c.rest_settle_s = -0.1; }), "rest_settle_s");
  ExpectInvalid(with([](CalibratorConfig& c) { c.contraction_settle_s = kNaN; }),
                "contraction_settle_s");
  ExpectInvalid(with([](CalibratorConfig& c) { c.mvc_quantile = 1.0; }), "mvc_quantile");
  ExpectInvalid(with([](CalibratorConfig& c) { c.rvc_quantile = 0.0; }), "rvc_quantile");
  ExpectInvalid(with([](CalibratorConfig& c) { c.margin_spread_factor = kNaN; }),
                "margin_spread_factor");
  ExpectInvalid(with([](CalibratorConfig& c) { c.margin_absolute_counts = -1.0; }),
                "margin_absolute_counts");
  ExpectInvalid(with([](CalibratorConfig& c) { c.max_saturated_fraction = 1.0; }),
                "max_saturated_fraction");
}

TEST(Calibrator, BadSessionNamesTheFieldAndKeepsTheState) {
  Calibrator calibrator(TestConfig());
  const auto with = [&calibrator](const std::function<void(CalibrationSession&)>& change) {
    return [&calibrator, change] {
      CalibrationSession session = TestSession(Method::kRvc);
      session.reference_activation = 0.5;
      change(session);
      calibrator.Start(session);
    };
  };
  ExpectInvalid(with([](CalibrationSession& s) { s.user = "../etc"; }), "user");
  ExpectInvalid(with([](CalibrationSession& s) { s.reference_activation = 0.0; }),
                "reference_activation");
  ExpectInvalid(with([](CalibrationSession& s) { s.reference_activation = 1.5; }),
                "reference_activation");
  ExpectInvalid(with([](CalibrationSession& s) { s.rest_duration_s = 0.9; }), "rest_duration_s");
  ExpectInvalid(with([](CalibrationSession& s) { s.contraction_duration_s = 11.0; }),
                "contraction_duration_s");
  ExpectInvalid(with([](CalibrationSession& s) { s.contraction_duration_s = kNaN; }),
                "contraction_duration_s");
  EXPECT_EQ(calibrator.phase(), Phase::kIdle);
}

CalibrationProfile UsableProfile() {
  CalibrationProfile profile;
  profile.set_user("ada");
  profile.set_channel(0);
  profile.set_rest_level(5.0);
  profile.set_rest_spread(0.5);
  profile.set_reference_level(105.0);
  return profile;
}

TEST(ActivationMap, ClampsAndMapsNaNToZero) {
  const ActivationMap map = ActivationMap::FromProfile(UsableProfile());
  EXPECT_TRUE(map.calibrated());
  EXPECT_FLOAT_EQ(map.Map(5.0f), 0.0f);
  EXPECT_FLOAT_EQ(map.Map(55.0f), 0.5f);
  EXPECT_FLOAT_EQ(map.Map(105.0f), 1.0f);
  EXPECT_FLOAT_EQ(map.Map(1000.0f), 1.0f);
  EXPECT_FLOAT_EQ(map.Map(0.0f), 0.0f);
  EXPECT_FLOAT_EQ(map.Map(-50.0f), 0.0f);
  EXPECT_FLOAT_EQ(map.Map(kNaN), 0.0f);
  EXPECT_FLOAT_EQ(map.Map(kInf), 1.0f);
  EXPECT_FLOAT_EQ(map.Map(-kInf), 0.0f);
}

TEST(ActivationMap, UncalibratedMapsEverythingToZero) {
  const ActivationMap map;
  EXPECT_FALSE(map.calibrated());
  EXPECT_FLOAT_EQ(map.Map(100.0f), 0.0f);
  EXPECT_FLOAT_EQ(map.Map(kInf), 0.0f);
  EXPECT_FLOAT_EQ(map.Map(kNaN), 0.0f);
}

TEST(ActivationMap, UnusableProfilesAreRejectedWithAReason) {
  const auto expect = [](const std::function<void(CalibrationProfile&)>& change,
                         const std::string& reason) {
    CalibrationProfile profile = UsableProfile();
    change(profile);
    ExpectInvalid([&profile] { ActivationMap::FromProfile(profile); }, reason);
  };
  expect([](CalibrationProfile& p) { p.set_reference_level(5.0); }, "not above rest_level");
  expect([](CalibrationProfile& p) { p.set_reference_level(4.0); }, "not above rest_level");
  expect([](CalibrationProfile& p) { p.set_rest_level(std::nan("")); }, "rest_level is nan");
  expect([](CalibrationProfile& p) { p.set_reference_level(std::nan("")); },
         "reference_level is nan");
  expect([](CalibrationProfile& p) { p.clear_reference_level(); }, "reference_level is missing");
  expect([](CalibrationProfile& p) { p.clear_rest_level(); }, "rest_level is missing");
  expect(
      [](CalibrationProfile& p) {
        p.set_method(CalibrationProfile::RVC);
        p.set_reference_activation(0.0);
      },
      "outside (0, 1]");
  expect(
      [](CalibrationProfile& p) {
        p.set_method(CalibrationProfile::RVC);
        p.set_reference_activation(1.5);
      },
      "outside (0, 1]");
  expect(
      [](CalibrationProfile& p) {
        p.set_method(CalibrationProfile::RVC);
        p.set_reference_activation(std::nan(""));
      },
      "outside (0, 1]");
  expect([](CalibrationProfile& p) { p.set_reference_activation(0.5); }, "method MVC");
  expect([](CalibrationProfile& p) { p.set_rest_spread(-1.0); }, "rest_spread");
  // The reason says whose profile it is.
  expect([](CalibrationProfile& p) { p.set_reference_level(1.0); }, "of 'ada' channel 0");
}

// A fresh directory under the test temp dir.
std::filesystem::path FreshDirectory(const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / ("tentacle_calibration_" + name);
  std::filesystem::remove_all(dir);
  return dir;
}

TEST(ProfileStore, SaveAndLoadRoundTrip) {
  const std::filesystem::path dir = FreshDirectory("roundtrip");
  ProfileStore store(dir);
  Calibrator calibrator = RunMvc();
  ASSERT_EQ(calibrator.phase(), Phase::kDone);
  const CalibrationProfile saved = calibrator.Profile();

  const std::filesystem::path path = store.Save(saved);
  EXPECT_EQ(path, dir / "ada" / "channel1.txtpb");
  EXPECT_TRUE(std::filesystem::is_regular_file(path));
  EXPECT_TRUE(store.Contains("ada", 1));
  EXPECT_FALSE(store.Contains("ada", 0));

  const CalibrationProfile loaded = store.Load("ada", 1);
  EXPECT_EQ(loaded.SerializeAsString(), saved.SerializeAsString());
  // Text format with a readable method name.
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  EXPECT_NE(text.find("user: \"ada\""), std::string::npos) << text;
  EXPECT_NE(text.find("method: MVC"), std::string::npos) << text;
}

TEST(ProfileStore, RemembersTheActiveUser) {
  const std::filesystem::path dir = FreshDirectory("active");
  ProfileStore store(dir);
  EXPECT_EQ(store.ActiveUser(), "");  // nothing recorded yet, not even the directory
  store.RememberActiveUser("ada");
  EXPECT_EQ(store.ActiveUser(), "ada");
  EXPECT_EQ(ProfileStore(dir).ActiveUser(), "ada");  // another process's store reads it
  store.RememberActiveUser("bob");
  EXPECT_EQ(store.ActiveUser(), "bob");
  EXPECT_THROW(store.RememberActiveUser("../etc"), std::invalid_argument);
  EXPECT_EQ(store.ActiveUser(), "bob");
  std::ofstream(dir / "active_user") << "../../etc\n";  // a damaged file names nobody
  EXPECT_EQ(store.ActiveUser(), "");
}

TEST(ProfileStore, ListsChannelsAndIgnoresStrayFiles) {
  const std::filesystem::path dir = FreshDirectory("channels");
  ProfileStore store(dir);
  CalibrationProfile profile = UsableProfile();
  profile.set_channel(2);
  store.Save(profile);
  profile.set_channel(0);
  store.Save(profile);
  std::ofstream(dir / "ada" / "notes.txt") << "hello\n";
  std::ofstream(dir / "ada" / "channel007.txtpb") << "\n";
  EXPECT_EQ(store.Channels("ada"), (std::vector<std::uint32_t>{0, 2}));
  EXPECT_TRUE(store.Channels("bob").empty());
  EXPECT_TRUE(store.Channels("../ada").empty());
}

TEST(ProfileStore, BadUserNamesCannotEscapeTheDirectory) {
  const std::filesystem::path dir = FreshDirectory("names");
  ProfileStore store(dir);
  for (const std::string& bad :
       {std::string(), std::string("."), std::string(".."), std::string("../etc"),
        std::string("a/b"), std::string("/abs"), std::string("a\\b"), std::string(".hidden"),
        std::string("-rf"), std::string("a b"), std::string("caf\xc3\xa9"), std::string(64, 'a'),
        std::string("ada\n")}) {
    EXPECT_FALSE(CheckUserName(bad).empty()) << "'" << bad << "'";
    EXPECT_THROW(store.PathFor(bad, 0), std::invalid_argument) << "'" << bad << "'";
    EXPECT_THROW(store.Load(bad, 0), std::invalid_argument) << "'" << bad << "'";
    EXPECT_FALSE(store.Contains(bad, 0));
    CalibrationProfile profile = UsableProfile();
    profile.set_user(bad);
    EXPECT_THROW(store.Save(profile), std::invalid_argument) << "'" << bad << "'";
  }
  EXPECT_FALSE(std::filesystem::exists(dir));  // nothing was written anywhere
  for (const std::string& good : {std::string("ada"), std::string("Ada.Lovelace_2-b"),
                                  std::string("7"), std::string(63, 'z')}) {
    EXPECT_TRUE(CheckUserName(good).empty()) << CheckUserName(good);
    EXPECT_EQ(store.PathFor(good, 3), dir / good / "channel3.txtpb");
  }
  EXPECT_NE(CheckUserName("a/b").find("may only contain"), std::string::npos);
}

TEST(ProfileStore, LoadFailuresNameTheFile) {
  const std::filesystem::path dir = FreshDirectory("failures");
  ProfileStore store(dir);
  const auto expect_config_error = [&store](const std::string& user, const std::string& part) {
    try {
      store.Load(user, 0);
      ADD_FAILURE() << "loaded " << user;
    } catch (const ConfigError& error) {
      const std::string what = error.what();
      EXPECT_NE(what.find("channel0.txtpb"), std::string::npos) << what;
      EXPECT_NE(what.find(part), std::string::npos) << what;
    }
  };
  expect_config_error("nobody", "cannot be read");

  // A profile copied into another user's directory.
  store.Save(UsableProfile());
  std::filesystem::create_directories(dir / "bob");
  std::filesystem::copy_file(dir / "ada" / "channel0.txtpb", dir / "bob" / "channel0.txtpb");
  expect_config_error("bob", "holds the profile of user 'ada'");

  // An unusable profile written by hand.
  std::filesystem::create_directories(dir / "eve");
  std::ofstream(dir / "eve" / "channel0.txtpb")
      << "user: \"eve\"\nrest_level: 50\nreference_level: 40\n";
  expect_config_error("eve", "not above rest_level");

  // A typo in a field name.
  std::filesystem::create_directories(dir / "tom");
  std::ofstream(dir / "tom" / "channel0.txtpb") << "user: \"tom\"\nrest_levle: 5\n";
  expect_config_error("tom", "rest_levle");

  // Saving an unusable profile is refused before anything is written.
  CalibrationProfile unusable = UsableProfile();
  unusable.set_user("zed");
  unusable.set_reference_level(1.0);
  EXPECT_THROW(store.Save(unusable), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(dir / "zed"));
}

TEST(ProfileStore, ProfilesWithoutTheNewerFieldsStillLoad) {
  const std::filesystem::path dir = FreshDirectory("compat");
  std::filesystem::create_directories(dir / "ada");
  std::ofstream(dir / "ada" / "channel0.txtpb")
      << "user: \"ada\"\ndate: \"2026-12-12T10:00:00Z\"\nchannel: 0\nmethod: MVC\n"
         "rest_level: 5\nrest_spread: 0.5\nreference_level: 120\n";
  const CalibrationProfile profile = ProfileStore(dir).Load("ada", 0);
  EXPECT_FALSE(profile.has_reference_quantile());
  EXPECT_FLOAT_EQ(ActivationMap::FromProfile(profile).Map(62.5f), 0.5f);
}

TEST(CalibratorSettings, OverridesOnlyTheFieldsSetAndNamesBadOnes) {
  tentacle::config::CalibratorSettings settings;
  tentacle::config::ParseText("mvc_quantile: 0.9\nwait_for_next_phase: true\n", "inline", settings);
  const CalibratorConfig config = CalibratorConfigFromSettings(settings);
  EXPECT_DOUBLE_EQ(config.mvc_quantile, 0.9);
  EXPECT_TRUE(config.wait_for_next_phase);
  EXPECT_DOUBLE_EQ(config.rvc_quantile, 0.5);
  EXPECT_DOUBLE_EQ(config.margin_spread_factor, 10.0);
  EXPECT_DOUBLE_EQ(config.sample_rate_hz, 1000.0);

  const std::filesystem::path dir = FreshDirectory("settings");
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "calibrator.txtpb").string();
  std::ofstream(path) << "max_saturated_fraction: 1.5\n";
  try {
    LoadCalibratorConfig(path);
    ADD_FAILURE();
  } catch (const ConfigError& error) {
    const std::string what = error.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("max_saturated_fraction"), std::string::npos) << what;
  }
  std::ofstream(path) << "rest_settle_s: 0\n";
  EXPECT_DOUBLE_EQ(LoadCalibratorConfig(path).rest_settle_s, 0.0);
}

}  // namespace
}  // namespace tentacle::calibration
