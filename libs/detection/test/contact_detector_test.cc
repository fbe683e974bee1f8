// Unit tests of the contact detector on seeded synthetic currents: a clean contact and its delay,
// spikes, once-per-motion, reset on stop and reversal, the robust baseline against the paper's
// failure mode, a speed-up that is not a contact, bad configs and non-finite samples. The
// behavioural tests run the paper's rule on 500 Hz signals (Paper500(), the library's defaults
// when they were written); irregular_sampling_test.cc runs the rig's defaults at 1 kHz.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "synthetic_current.h"
#include "tentacle/detection/contact_detector.h"

namespace tentacle::detection {
namespace {

using synthetic::ContactRiseMa;
using synthetic::MotionCurrentMa;
using synthetic::Render;
using synthetic::Sample;
using synthetic::Scenario;
using synthetic::Window;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kStartS = 0.5;    // motion start in every scenario
constexpr double kContactS = 2.0;  // contact onset; Paper500() is armed from 1.2 s
constexpr double kVelocityRadS = 1.0;
// The paper's mean detection delay; ours must not be worse at 500 Hz.
constexpr double kPaperDelayS = 0.128;

// The paper's rule on a 500 Hz grid, the rate of the synthetic signals (synthetic::Scenario).
ContactDetectorConfig Paper500() {
  ContactDetectorConfig config = PaperRule();
  config.sample_rate_hz = 500.0;
  return config;
}

using synthetic::Detect;

// One motion from kStartS, contact at kContactS rising at `rate_ma_s`.
Scenario ContactScenario(double rate_ma_s, std::uint32_t seed) {
  Scenario s;
  s.seed = seed;
  s.current_ma = [rate_ma_s](double t) {
    return MotionCurrentMa(t, kStartS) + ContactRiseMa(t, kContactS, rate_ma_s);
  };
  s.velocity_rad_s = [](double t) { return Window(t, kStartS, 1e9, kVelocityRadS); };
  return s;
}

TEST(ContactDetectorConfig, DefaultsAreTheRigsAndValid) {
  const ContactDetectorConfig c;
  EXPECT_EQ(ValidateConfig(c), "");
  // deploy/sim-rig/detection.txtpb relies on these (detection_settings_test loads it).
  EXPECT_EQ(c.sample_rate_hz, 500.0);
  EXPECT_EQ(c.cutoff_hz, 3.0);
  EXPECT_EQ(c.settle_s, 0.6);
  EXPECT_EQ(c.baseline_s, 0.4);
  EXPECT_EQ(c.k, 4.0);
  EXPECT_EQ(c.consecutive, 3);
  EXPECT_TRUE(c.motion_compensation);
  EXPECT_FALSE(c.robust);
  EXPECT_EQ(c.max_gap_s, 0.25);
  ContactDetector detector{c};
  EXPECT_EQ(detector.baseline_samples(), 200);
  EXPECT_EQ(detector.settle_samples(), 300);
}

TEST(ContactDetectorConfig, PaperRuleIsThePlainRuleOnTheSameGrid) {
  const ContactDetectorConfig paper = PaperRule();
  EXPECT_EQ(ValidateConfig(paper), "");
  EXPECT_FALSE(paper.motion_compensation);
  EXPECT_EQ(paper.cutoff_hz, 15.0);
  EXPECT_EQ(paper.settle_s, 0.2);
  EXPECT_EQ(paper.baseline_s, 0.5);
  const ContactDetectorConfig defaults;
  EXPECT_EQ(paper.sample_rate_hz, defaults.sample_rate_hz);
  EXPECT_EQ(paper.k, defaults.k);
  EXPECT_EQ(paper.consecutive, defaults.consecutive);
  EXPECT_EQ(paper.median_samples, defaults.median_samples);
  EXPECT_EQ(paper.robust, defaults.robust);
  ContactDetector detector{Paper500()};
  EXPECT_EQ(detector.baseline_samples(), 250);
  EXPECT_EQ(detector.settle_samples(), 100);
}

TEST(ContactDetectorConfig, RejectsBadValuesNamingTheField) {
  struct Case {
    const char* field;
    void (*mutate)(ContactDetectorConfig&);
  };
  const Case cases[] = {
      {"sample_rate_hz", [](ContactDetectorConfig& c) { c.sample_rate_hz = kNaN; }},
      {"sample_rate_hz", [](ContactDetectorConfig& c) { c.sample_rate_hz = 0.0; }},
      {"cutoff_hz", [](ContactDetectorConfig& c) { c.cutoff_hz = kNaN; }},
      {"cutoff_hz", [](ContactDetectorConfig& c) { c.cutoff_hz = 0.0; }},
      {"cutoff_hz", [](ContactDetectorConfig& c) { c.cutoff_hz = 500.0; }},  // = Nyquist at 1000
      {"cutoff_hz", [](ContactDetectorConfig& c) { c.cutoff_hz = 600.0; }},
      {"median_samples", [](ContactDetectorConfig& c) { c.median_samples = 2; }},
      {"median_samples", [](ContactDetectorConfig& c) { c.median_samples = 9; }},
      {"median_samples", [](ContactDetectorConfig& c) { c.median_samples = 0; }},
      {"settle_s", [](ContactDetectorConfig& c) { c.settle_s = -0.1; }},
      {"settle_s", [](ContactDetectorConfig& c) { c.settle_s = kNaN; }},
      {"baseline_s", [](ContactDetectorConfig& c) { c.baseline_s = kNaN; }},
      {"baseline_s", [](ContactDetectorConfig& c) { c.baseline_s = 0.0; }},
      {"baseline_s", [](ContactDetectorConfig& c) { c.baseline_s = 0.005; }},  // 5 samples
      {"k", [](ContactDetectorConfig& c) { c.k = 0.0; }},
      {"k", [](ContactDetectorConfig& c) { c.k = -4.0; }},
      {"k", [](ContactDetectorConfig& c) { c.k = kNaN; }},
      {"k", [](ContactDetectorConfig& c) { c.k = std::numeric_limits<double>::infinity(); }},
      {"consecutive", [](ContactDetectorConfig& c) { c.consecutive = -1; }},
      {"motion_threshold_rad_s", [](ContactDetectorConfig& c) { c.motion_threshold_rad_s = kNaN; }},
      {"motion_threshold_rad_s", [](ContactDetectorConfig& c) { c.motion_threshold_rad_s = -1; }},
      {"min_sigma_ma_s", [](ContactDetectorConfig& c) { c.min_sigma_ma_s = -1.0; }},
      {"max_gap_s", [](ContactDetectorConfig& c) { c.max_gap_s = kNaN; }},
      {"max_gap_s", [](ContactDetectorConfig& c) { c.max_gap_s = 0.0; }},
      {"max_gap_s", [](ContactDetectorConfig& c) { c.max_gap_s = 0.0015; }},  // < 2 periods
      {"max_gap_s", [](ContactDetectorConfig& c) { c.max_gap_s = 1e4; }},     // > 2^20 points
  };
  for (const Case& test : cases) {
    ContactDetectorConfig config;
    test.mutate(config);
    const std::string error = ValidateConfig(config);
    EXPECT_EQ(error.rfind(std::string(test.field) + ":", 0), 0u) << test.field << " -> " << error;
    try {
      ContactDetector detector(config);
      ADD_FAILURE() << "accepted a bad " << test.field;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(e.what(), error);
    }
  }
  ContactDetectorConfig short_baseline;
  short_baseline.baseline_s = 0.01;
  EXPECT_NE(ValidateConfig(short_baseline).find("5 samples"), std::string::npos)
      << ValidateConfig(short_baseline);
  ContactDetectorConfig above_nyquist;
  above_nyquist.cutoff_hz = 600.0;
  EXPECT_NE(ValidateConfig(above_nyquist).find("Nyquist"), std::string::npos);
}

TEST(ContactDetector, CleanContactIsDetectedOnceWithinThePapersDelay) {
  std::printf("detection delay on one seeded contact (500 Hz, the paper's rule):\n");
  double previous_delay_s = 1.0;
  for (const double rate_ma_s : {500.0, 1000.0, 2000.0}) {
    const auto detections = Detect(Paper500(), Render(ContactScenario(rate_ma_s, 7)));
    ASSERT_EQ(detections.size(), 1u) << rate_ma_s << " mA/s";
    const Detection& d = detections.front();
    const double delay_s = d.t_s - kContactS;
    std::printf(
        "  ramp %5.0f mA/s: %5.1f ms, slope %6.0f mA/s, threshold %4.0f mA/s (mu %5.1f, "
        "sigma %5.1f)\n",
        rate_ma_s, delay_s * 1e3, d.slope_ma_s, d.threshold_ma_s, d.mean_ma_s, d.std_ma_s);
    EXPECT_GT(delay_s, 0.0);
    EXPECT_LT(delay_s, kPaperDelayS);
    EXPECT_LE(delay_s, previous_delay_s) << "a steeper contact must not be found later";
    previous_delay_s = delay_s;
    EXPECT_GT(d.slope_ma_s, d.threshold_ma_s);
    EXPECT_NEAR(d.threshold_ma_s, d.mean_ma_s + 4.0 * d.std_ma_s, 1e-9);
    EXPECT_GE(d.std_ma_s, Paper500().min_sigma_ma_s);
    EXPECT_DOUBLE_EQ(d.motion_start_s, kStartS);
    EXPECT_NEAR(d.filtered_ma, synthetic::kMovingMa + rate_ma_s * delay_s, 40.0);
  }
}

TEST(ContactDetector, DetectsNineOutOfTenContactsOverSeeds) {
  // The paper reports > 90 % success on a 200 g object; here over 100 seeded noise draws.
  std::printf("detection over 100 seeds (500 Hz, the paper's rule):\n");
  for (const double rate_ma_s : {500.0, 1000.0, 2000.0}) {
    int hits = 0;
    int early = 0;
    double sum_delay_s = 0.0;
    double max_delay_s = 0.0;
    for (std::uint32_t seed = 100; seed < 200; ++seed) {
      const auto detections = Detect(Paper500(), Render(ContactScenario(rate_ma_s, seed)));
      if (detections.empty()) continue;
      const double delay_s = detections.front().t_s - kContactS;
      if (delay_s < 0.0) {
        ++early;
      } else if (delay_s < kPaperDelayS) {
        ++hits;
        sum_delay_s += delay_s;
        max_delay_s = std::max(max_delay_s, delay_s);
      }
    }
    std::printf("  ramp %5.0f mA/s: %3d/100 within 128 ms, %d early, mean %5.1f ms, max %5.1f ms\n",
                rate_ma_s, hits, early, hits ? 1e3 * sum_delay_s / hits : 0.0, 1e3 * max_delay_s);
    EXPECT_GE(hits, 90) << rate_ma_s << " mA/s";
    EXPECT_LE(early, 5) << rate_ma_s << " mA/s";
  }
}

TEST(ContactDetector, FalseAlarmsOnNoiseAloneAreRare) {
  // 10 s armed on white noise with no contact, 100 seeds. The slope of low-passed noise is
  // correlated over about 1/(2 pi fc), so four samples at 500 Hz add little protection, and a
  // 0.5 s baseline holds only ~15 independent slope values, so sigma is sometimes underestimated.
  int false_alarms = 0;
  for (std::uint32_t seed = 500; seed < 600; ++seed) {
    Scenario s = ContactScenario(0.0, seed);
    s.duration_s = 11.2;
    false_alarms += static_cast<int>(Detect(Paper500(), Render(s)).size());
  }
  std::printf("false alarms: %d of 100 motions with 10 s armed on noise alone\n", false_alarms);
  EXPECT_LE(false_alarms, 8);
}

TEST(ContactDetector, AtAPythonLoopRateTheDelayApproachesThePapersFigure) {
  // The paper blames the 128 ms mostly on the consecutive-sample rule; four samples take 128 ms
  // at 31.25 Hz, a plausible rate for a Python loop polling the servos (our inference: the paper
  // gives no rate). Run the same detector there (cutoff scaled down to stay below Nyquist).
  ContactDetectorConfig config = Paper500();
  config.sample_rate_hz = 31.25;
  config.cutoff_hz = 5.0;
  double sum_delay_s = 0.0;
  int hits = 0;
  for (std::uint32_t seed = 300; seed < 400; ++seed) {
    Scenario s = ContactScenario(1000.0, seed);
    s.rate_hz = config.sample_rate_hz;
    const auto detections = Detect(config, Render(s));
    if (detections.size() != 1 || detections[0].t_s < kContactS) continue;
    ++hits;
    sum_delay_s += detections[0].t_s - kContactS;
  }
  const double mean_delay_s = sum_delay_s / std::max(hits, 1);
  std::printf("at 31.25 Hz, 5 Hz cutoff, 1 A/s: %d/100 detected, mean delay %.1f ms\n", hits,
              1e3 * mean_delay_s);
  EXPECT_GE(hits, 90);
  EXPECT_GT(mean_delay_s, 4.0 / config.sample_rate_hz);  // at least the four samples
  EXPECT_LT(mean_delay_s, 0.25);
}

TEST(ContactDetector, IsolatedSingleSampleSpikesAreNotContacts) {
  Scenario s = ContactScenario(0.0, 11);  // no contact at all
  std::vector<Sample> samples = Render(s);
  // 30 one-sample glitches of +-300 mA while armed, at least 40 ms apart.
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> gap(20, 60);
  int spikes = 0;
  for (std::size_t i = 650; i < samples.size() && spikes < 30; i += gap(rng), ++spikes) {
    samples[i].current_ma += (spikes % 3 == 2 ? -300.0 : 300.0);
  }
  ASSERT_EQ(spikes, 30);
  EXPECT_TRUE(Detect(Paper500(), samples).empty());
  ContactDetectorConfig robust = Paper500();
  robust.robust = true;
  EXPECT_TRUE(Detect(robust, samples).empty());
  // Why the running median is there: without it the low-pass turns each glitch into several
  // samples of steep slope, and the consecutive-sample rule alone lets them through.
  ContactDetectorConfig no_median = Paper500();
  no_median.median_samples = 1;
  EXPECT_FALSE(Detect(no_median, samples).empty());
}

TEST(ContactDetector, RunningMedianRemovesSpikesShorterThanHalfItsWindow) {
  // On a constant current, a spike the median removes leaves the filtered current exactly flat.
  for (const int median : {1, 3, 5, 7}) {
    for (int width = 1; width <= 3; ++width) {
      ContactDetectorConfig config = Paper500();
      config.median_samples = median;
      ContactDetector detector(config);
      double max_deviation_ma = 0.0;
      for (int i = 0; i < 200; ++i) {
        const double current = (i >= 100 && i < 100 + width) ? 360.0 : 60.0;
        detector.Update(i / 500.0, current, kVelocityRadS);
        max_deviation_ma = std::max(max_deviation_ma, std::fabs(detector.filtered_ma() - 60.0));
      }
      if (width <= median / 2) {
        EXPECT_LT(max_deviation_ma, 1e-9) << "median " << median << ", spike of " << width;
      } else {
        EXPECT_GT(max_deviation_ma, 1.0) << "median " << median << ", spike of " << width;
      }
    }
  }
}

TEST(ContactDetector, ReportsOnlyOncePerMotion) {
  Scenario s = ContactScenario(1000.0, 3);
  // A second, larger rise later in the same motion.
  s.current_ma = [](double t) {
    return MotionCurrentMa(t, kStartS) + ContactRiseMa(t, kContactS, 1000.0, 300.0) +
           ContactRiseMa(t, 3.0, 2000.0, 600.0);
  };
  ContactDetector detector{Paper500()};
  int detections = 0;
  for (const Sample& sample : Render(s)) {
    if (detector.Update(sample.t_s, sample.current_ma, sample.velocity_rad_s)) ++detections;
    if (sample.t_s > kContactS + kPaperDelayS) {
      EXPECT_EQ(detector.phase(), Phase::kDetected) << sample.t_s;
    }
  }
  EXPECT_EQ(detections, 1);
  EXPECT_EQ(detector.motions(), 1);
}

TEST(ContactDetector, StopResetsAndTheNextMotionDetectsAgain) {
  // Motion 1: 0.5..2.5 s with contact at 2.0 s. Motion 2: 3.0..6.0 s with contact at 5.0 s.
  Scenario s;
  s.seed = 21;
  s.duration_s = 6.0;
  s.current_ma = [](double t) {
    if (t < 3.0) return MotionCurrentMa(t, kStartS) + (t < 2.5 ? ContactRiseMa(t, 2.0, 1000.0) : 0);
    return MotionCurrentMa(t, 3.0) + ContactRiseMa(t, 5.0, 1000.0);
  };
  s.velocity_rad_s = [](double t) {
    return Window(t, kStartS, 2.5, kVelocityRadS) + Window(t, 3.0, 9.0, kVelocityRadS);
  };
  ContactDetector detector{Paper500()};
  std::vector<Detection> detections;
  for (const Sample& sample : Render(s)) {
    if (auto d = detector.Update(sample.t_s, sample.current_ma, sample.velocity_rad_s)) {
      detections.push_back(*d);
    }
    if (sample.t_s >= 2.5 && sample.t_s < 3.0) {
      ASSERT_EQ(detector.phase(), Phase::kIdle) << sample.t_s;
      ASSERT_TRUE(std::isnan(detector.threshold_ma_s()));
    }
    if (sample.t_s >= 3.0 && sample.t_s < 3.19) {
      ASSERT_EQ(detector.phase(), Phase::kSettling) << sample.t_s;
    }
  }
  ASSERT_EQ(detections.size(), 2u);
  EXPECT_DOUBLE_EQ(detections[0].motion_start_s, kStartS);
  EXPECT_DOUBLE_EQ(detections[1].motion_start_s, 3.0);
  EXPECT_GT(detections[1].t_s, 5.0);
  EXPECT_LT(detections[1].t_s, 5.0 + kPaperDelayS);
  EXPECT_EQ(detector.motions(), 2);
}

TEST(ContactDetector, StopDuringTheBaselineRestartsIt) {
  ContactDetector detector{Paper500()};
  // 0.8 s of motion (settling 0.2 s, then 0.6 s > 0.5 s baseline would arm) with a 1-sample stop
  // at 0.5 s: the baseline must start over, so the detector is not armed at the end.
  for (int i = 0; i < 400; ++i) {
    const double velocity = i == 250 ? 0.0 : kVelocityRadS;
    detector.Update(i / 500.0, 60.0, velocity);
  }
  EXPECT_EQ(detector.phase(), Phase::kBaseline);
  EXPECT_EQ(detector.motions(), 2);
}

TEST(ContactDetector, ReversalResetsAndTheLoadIsJudgedInTheNewDirection) {
  // Forward 0.5..2.5 s with a contact at 2.0 s, then straight to reverse (no stop in between);
  // in reverse the current is negative and a load makes it more negative, contact at 4.5 s.
  Scenario s;
  s.seed = 33;
  s.duration_s = 5.5;
  s.current_ma = [](double t) {
    if (t < 2.5) return MotionCurrentMa(t, kStartS) + ContactRiseMa(t, 2.0, 1000.0, 300.0);
    return -MotionCurrentMa(t, 2.5) - ContactRiseMa(t, 4.5, 1000.0);
  };
  s.velocity_rad_s = [](double t) {
    return Window(t, kStartS, 2.5, kVelocityRadS) + Window(t, 2.5, 9.0, -kVelocityRadS);
  };
  const std::vector<Sample> samples = Render(s);
  ContactDetector detector{Paper500()};
  std::vector<Detection> detections;
  for (const Sample& sample : samples) {
    if (auto d = detector.Update(sample.t_s, sample.current_ma, sample.velocity_rad_s)) {
      detections.push_back(*d);
    }
    if (sample.t_s >= 2.5 && sample.t_s < 2.69) {
      ASSERT_EQ(detector.phase(), Phase::kSettling) << sample.t_s;
    }
  }
  ASSERT_EQ(detections.size(), 2u);
  EXPECT_LT(detections[0].t_s, 2.0 + kPaperDelayS);
  EXPECT_DOUBLE_EQ(detections[1].motion_start_s, 2.5);
  EXPECT_GT(detections[1].t_s, 4.5);
  EXPECT_LT(detections[1].t_s, 4.5 + kPaperDelayS);
  EXPECT_GT(detections[1].slope_ma_s, 0.0) << "slopes are directed: a rising load is positive";
  EXPECT_EQ(detector.motions(), 2);

  // Undirected, the reverse contact is a falling current and is not a rise.
  ContactDetectorConfig undirected = Paper500();
  undirected.directional = false;
  const auto plain = Detect(undirected, samples);
  ASSERT_EQ(plain.size(), 1u);
  EXPECT_LT(plain[0].t_s, 2.5);
}

// The paper's failure mode: a short bump of current inside the baseline (a snag, a loose cable)
// inflates sigma so the threshold ends up above the contact's slope.
Scenario BaselineBumpScenario(std::uint32_t seed) {
  Scenario s = ContactScenario(1000.0, seed);
  s.current_ma = [](double t) {
    const double bump_ma = t >= 0.9 && t < 0.93 ? 40.0 : 0.0;  // inside the 0.7..1.2 s baseline
    return MotionCurrentMa(t, kStartS) + bump_ma + ContactRiseMa(t, kContactS, 1000.0, 500.0);
  };
  return s;
}

TEST(ContactDetector, RobustBaselineFindsTheContactThePlainRuleMisses) {
  const std::vector<Sample> samples = Render(BaselineBumpScenario(8));
  ContactDetectorConfig plain = Paper500();
  ContactDetectorConfig robust = Paper500();
  robust.robust = true;

  ContactDetector plain_detector(plain);
  ContactDetector robust_detector(robust);
  std::vector<Detection> plain_hits;
  std::vector<Detection> robust_hits;
  for (const Sample& s : samples) {
    if (auto d = plain_detector.Update(s.t_s, s.current_ma, s.velocity_rad_s))
      plain_hits.push_back(*d);
    if (auto d = robust_detector.Update(s.t_s, s.current_ma, s.velocity_rad_s)) {
      robust_hits.push_back(*d);
    }
  }
  std::printf(
      "baseline bump: plain threshold %.0f mA/s (sigma %.0f), robust %.0f mA/s (sigma %.0f)\n",
      plain_detector.threshold_ma_s(), plain_detector.std_ma_s(), robust_detector.threshold_ma_s(),
      robust_detector.std_ma_s());
  EXPECT_TRUE(plain_hits.empty()) << "plain rule found it at " << plain_hits.front().t_s;
  EXPECT_GT(plain_detector.threshold_ma_s(), 1000.0) << "the bump should inflate the threshold";
  ASSERT_EQ(robust_hits.size(), 1u);
  EXPECT_GT(robust_hits[0].t_s, kContactS);
  EXPECT_LT(robust_hits[0].t_s, kContactS + kPaperDelayS);
  EXPECT_LT(robust_detector.threshold_ma_s(), 0.5 * plain_detector.threshold_ma_s());

  // Without the bump both find it: the bump, not the signal, is what the plain rule fails on.
  const auto clean = Render(ContactScenario(1000.0, 8));
  EXPECT_EQ(Detect(plain, clean).size(), 1u);
  EXPECT_EQ(Detect(robust, clean).size(), 1u);
}

// The user speeds up: friction rises so the current steps up by 10 mA over 50 ms, then stays flat.
Scenario SpeedUpScenario(std::uint32_t seed, bool with_contact) {
  Scenario s;
  s.seed = seed;
  s.current_ma = [with_contact](double t) {
    const double friction_ma = std::clamp((t - 1.8) / 0.05, 0.0, 1.0) * 10.0;
    return MotionCurrentMa(t, kStartS) + friction_ma +
           (with_contact ? ContactRiseMa(t, 3.0, 1000.0) : 0.0);
  };
  s.velocity_rad_s = [](double t) {
    if (t < kStartS) return 0.0;
    return t < 1.8 ? kVelocityRadS : 1.5 * kVelocityRadS;
  };
  return s;
}

TEST(ContactDetector, SpeedingUpIsNotAContact) {
  ContactDetectorConfig robust = Paper500();
  robust.robust = true;
  for (std::uint32_t seed : {41u, 42u, 43u}) {
    const auto speed_up = Render(SpeedUpScenario(seed, false));
    EXPECT_TRUE(Detect(Paper500(), speed_up).empty()) << seed;
    EXPECT_TRUE(Detect(robust, speed_up).empty()) << seed;
    // The same motion with a real contact after the speed-up is still found, by both.
    const auto contact = Render(SpeedUpScenario(seed, true));
    for (const auto& config : {Paper500(), robust}) {
      const auto detections = Detect(config, contact);
      ASSERT_EQ(detections.size(), 1u) << seed;
      EXPECT_GT(detections[0].t_s, 3.0);
      EXPECT_LT(detections[0].t_s, 3.0 + kPaperDelayS);
    }
  }
}

// A user whose speed wanders (two slow sines around 3 rad/s, as an unsteady contraction gives):
// the current follows the speed through friction and the speed's change through inertia, with
// synthetic_current.h's gains.
constexpr double kFrictionMaPerRadS = 30.0;
constexpr double kInertiaMaPerRadS2 = 4.0;

Scenario WanderingUserScenario(std::uint32_t seed, bool contact) {
  return synthetic::WanderingUser(seed, contact, kStartS, kContactS, 4.0, 500.0);
}

TEST(ContactDetector, MotionCompensationTakesTheUsersSpeedOutOfTheSlope) {
  ContactDetectorConfig plain = Paper500();
  ContactDetectorConfig compensated = Paper500();
  compensated.motion_compensation = true;
  double plain_delay_sum_s = 0.0, compensated_delay_sum_s = 0.0, max_delay_s = 0.0;
  int plain_found = 0;
  for (std::uint32_t seed = 1; seed <= 10; ++seed) {
    // No object: no contact either way.
    const auto free_motion = Render(WanderingUserScenario(seed, false));
    EXPECT_TRUE(Detect(compensated, free_motion).empty()) << "seed " << seed;
    const auto samples = Render(WanderingUserScenario(seed, true));
    const auto detections = Detect(compensated, samples);
    ASSERT_EQ(detections.size(), 1u) << "seed " << seed;
    const double delay_s = detections[0].t_s - kContactS;
    EXPECT_GE(delay_s, 0.0) << "seed " << seed;
    EXPECT_LT(delay_s, 0.05) << "seed " << seed;
    compensated_delay_sum_s += delay_s;
    max_delay_s = std::max(max_delay_s, delay_s);
    // The fit finds the friction and inertia the current was made with (the same low-pass is on
    // both sides of the fit, so it does not bias the gains).
    EXPECT_NEAR(detections[0].velocity_gain, kFrictionMaPerRadS, 3.0) << "seed " << seed;
    EXPECT_NEAR(detections[0].acceleration_gain, kInertiaMaPerRadS2, 1.0) << "seed " << seed;
    // The plain rule's threshold has to clear the speed's swings, so it is far higher and the
    // contact is found later, if at all.
    const auto plain_detections = Detect(plain, samples);
    if (!plain_detections.empty() && plain_detections[0].t_s >= kContactS) {
      ++plain_found;
      plain_delay_sum_s += plain_detections[0].t_s - kContactS;
      EXPECT_GT(plain_detections[0].threshold_ma_s, 2.0 * detections[0].threshold_ma_s)
          << "seed " << seed;
    }
  }
  const double compensated_mean_s = compensated_delay_sum_s / 10.0;
  const double plain_mean_s = plain_found ? plain_delay_sum_s / plain_found : 1.0;
  std::printf(
      "wandering user, 10 seeds: compensated: 10 found, mean delay %.1f ms, max %.1f ms; "
      "plain: %d found, mean delay %.1f ms\n",
      1e3 * compensated_mean_s, 1e3 * max_delay_s, plain_found, 1e3 * plain_mean_s);
  EXPECT_LT(compensated_mean_s, 0.75 * plain_mean_s);
}

TEST(ContactDetector, MotionCompensationWithoutSpeedChangesIsThePlainRule) {
  // A constant speed gives nothing to fit: the gains are 0 and the detection is the plain one.
  ContactDetectorConfig compensated = Paper500();
  compensated.motion_compensation = true;
  const auto samples = Render(ContactScenario(1000.0, 7));
  const auto plain = Detect(Paper500(), samples);
  const auto fitted = Detect(compensated, samples);
  ASSERT_EQ(plain.size(), 1u);
  ASSERT_EQ(fitted.size(), 1u);
  EXPECT_DOUBLE_EQ(fitted[0].t_s, plain[0].t_s);
  EXPECT_DOUBLE_EQ(fitted[0].threshold_ma_s, plain[0].threshold_ma_s);
  EXPECT_EQ(fitted[0].velocity_gain, 0.0);
  EXPECT_EQ(fitted[0].acceleration_gain, 0.0);
}

// Reference statistics computed here independently (sorting, not nth_element).
void ExpectBaselineStatistics(bool robust, double baseline_s) {
  ContactDetectorConfig config = Paper500();
  config.robust = robust;
  config.baseline_s = baseline_s;
  ContactDetector detector(config);
  std::vector<double> slopes;
  for (const Sample& s : Render(ContactScenario(0.0, 55))) {
    const Phase before = detector.phase();
    detector.Update(s.t_s, s.current_ma, s.velocity_rad_s);
    if (before == Phase::kBaseline) slopes.push_back(detector.slope_ma_s());
    if (detector.phase() == Phase::kArmed) break;
  }
  ASSERT_EQ(detector.phase(), Phase::kArmed);
  ASSERT_EQ(slopes.size(), static_cast<std::size_t>(detector.baseline_samples()));
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  };
  double mu = 0.0;
  double sigma = 0.0;
  if (robust) {
    mu = median(slopes);
    std::vector<double> deviations;
    for (double x : slopes) deviations.push_back(std::fabs(x - mu));
    sigma = 1.4826 * median(deviations);
  } else {
    mu = std::accumulate(slopes.begin(), slopes.end(), 0.0) / static_cast<double>(slopes.size());
    double sum_sq = 0.0;
    for (double x : slopes) sum_sq += (x - mu) * (x - mu);
    sigma = std::sqrt(sum_sq / static_cast<double>(slopes.size() - 1));
  }
  ASSERT_GT(sigma, config.min_sigma_ma_s) << "the floor would hide the statistic under test";
  EXPECT_NEAR(detector.mean_ma_s(), mu, 1e-9);
  EXPECT_NEAR(detector.std_ma_s(), sigma, 1e-9);
  EXPECT_NEAR(detector.threshold_ma_s(), mu + 4.0 * sigma, 1e-9);
}

TEST(ContactDetector, BaselineStatisticsMatchAReference) {
  ExpectBaselineStatistics(false, 0.5);   // 250 samples
  ExpectBaselineStatistics(true, 0.5);    // even count: mean of the two central values
  ExpectBaselineStatistics(true, 0.502);  // 251 samples: the central value
  ExpectBaselineStatistics(false, 0.502);
}

TEST(ContactDetector, FlatBaselineUsesTheSigmaFloor) {
  // A noiseless, constant current: sigma is 0, so the floor alone sets the margin.
  ContactDetector detector{Paper500()};
  for (int i = 0; i < 700; ++i) detector.Update(i / 500.0, 60.0, kVelocityRadS);
  ASSERT_EQ(detector.phase(), Phase::kArmed);
  EXPECT_DOUBLE_EQ(detector.std_ma_s(), 30.0);
  EXPECT_NEAR(detector.threshold_ma_s(), 120.0, 1e-9);
  // One quantisation step up (2.69 mA) is not a contact.
  for (int i = 700; i < 1000; ++i) {
    EXPECT_FALSE(detector.Update(i / 500.0, 60.0 + synthetic::kCurrentStepMa, kVelocityRadS));
  }
}

TEST(ContactDetector, NonFiniteSamplesDoNotPoisonTheState) {
  std::vector<Sample> samples = Render(ContactScenario(1000.0, 61));
  // Lost readings in every phase: a lone NaN every 37 samples, a burst of 5, infinities, NaN
  // velocities.
  for (std::size_t i = 0; i < samples.size(); i += 37) samples[i].current_ma = kNaN;
  for (std::size_t i = 800; i < 805; ++i) samples[i].current_ma = kNaN;
  samples[900].current_ma = std::numeric_limits<double>::infinity();
  samples[910].velocity_rad_s = kNaN;
  samples[400].velocity_rad_s = kNaN;  // during settling

  ContactDetector detector{Paper500()};
  std::vector<Detection> detections;
  std::int64_t expected_invalid = 0;
  for (const Sample& s : samples) {
    if (!std::isfinite(s.current_ma) || !std::isfinite(s.velocity_rad_s)) ++expected_invalid;
    const Phase before = detector.phase();
    if (auto d = detector.Update(s.t_s, s.current_ma, s.velocity_rad_s)) detections.push_back(*d);
    if (s.t_s > 0.0) {
      ASSERT_TRUE(std::isfinite(detector.filtered_ma())) << s.t_s;
      ASSERT_TRUE(std::isfinite(detector.slope_ma_s())) << s.t_s;
    }
    if (!std::isfinite(s.current_ma)) {
      EXPECT_EQ(detector.run_length(), 0) << "a lost reading breaks the run";
      // A lost reading keeps the motion state; only the settling clock runs on.
      EXPECT_TRUE(detector.phase() == before ||
                  (before == Phase::kSettling && detector.phase() == Phase::kBaseline))
          << s.t_s;
    }
    if (detector.phase() == Phase::kArmed) {
      ASSERT_TRUE(std::isfinite(detector.threshold_ma_s()));
    }
  }
  EXPECT_EQ(detector.invalid_samples(), expected_invalid);
  EXPECT_EQ(detector.motions(), 1);
  ASSERT_EQ(detections.size(), 1u);
  EXPECT_GT(detections[0].t_s, kContactS);
  EXPECT_LT(detections[0].t_s, kContactS + kPaperDelayS);
  EXPECT_TRUE(std::isfinite(detections[0].threshold_ma_s));
}

TEST(ContactDetector, NaNBeforeTheFirstReadingLeavesTheFilterUnprimed) {
  ContactDetector detector{Paper500()};
  EXPECT_FALSE(detector.Update(0.0, kNaN, kVelocityRadS));
  EXPECT_TRUE(std::isnan(detector.filtered_ma()));
  EXPECT_EQ(detector.phase(), Phase::kIdle);
  EXPECT_FALSE(detector.Update(0.002, 60.0, kVelocityRadS));
  EXPECT_DOUBLE_EQ(detector.filtered_ma(), 60.0);  // primed on the first valid reading
  EXPECT_DOUBLE_EQ(detector.slope_ma_s(), 0.0);
  EXPECT_EQ(detector.invalid_samples(), 1);
}

TEST(ContactDetector, ResetForgetsEverything) {
  ContactDetector detector{Paper500()};
  const auto samples = Render(ContactScenario(1000.0, 71));
  int first = 0;
  for (const Sample& s : samples)
    first += detector.Update(s.t_s, s.current_ma, s.velocity_rad_s) ? 1 : 0;
  detector.Reset();
  EXPECT_EQ(detector.phase(), Phase::kIdle);
  EXPECT_TRUE(std::isnan(detector.filtered_ma()));
  EXPECT_EQ(detector.motions(), 0);
  int second = 0;
  for (const Sample& s : samples)
    second += detector.Update(s.t_s, s.current_ma, s.velocity_rad_s) ? 1 : 0;
  EXPECT_EQ(first, 1);
  EXPECT_EQ(second, 1);
}

TEST(ContactDetector, ConsecutiveCountIsMoreThanN) {
  // With a noiseless ramp the slope stays above threshold from some sample on; detection must come
  // exactly `consecutive` samples after the first sample above it (the N+1-th in a row).
  for (const int consecutive : {0, 1, 3, 10}) {
    ContactDetectorConfig config = Paper500();
    config.consecutive = consecutive;
    config.median_samples = 1;
    ContactDetector detector(config);
    int first_above = -1;
    int detected_at = -1;
    for (int i = 0; i < 2000 && detected_at < 0; ++i) {
      const double t = i / 500.0;
      const double current = MotionCurrentMa(t, 0.0) + ContactRiseMa(t, 1.5, 1000.0);
      const bool hit = detector.Update(t, current, kVelocityRadS).has_value();
      if (detector.phase() == Phase::kArmed || detector.phase() == Phase::kDetected) {
        if (detector.slope_ma_s() > detector.threshold_ma_s() && first_above < 0) first_above = i;
      }
      if (hit) detected_at = i;
    }
    ASSERT_GE(first_above, 0);
    EXPECT_EQ(detected_at - first_above, consecutive) << "consecutive = " << consecutive;
  }
}

TEST(PhaseName, NamesEveryPhase) {
  std::set<std::string> names;
  for (Phase p :
       {Phase::kIdle, Phase::kSettling, Phase::kBaseline, Phase::kArmed, Phase::kDetected}) {
    names.insert(PhaseName(p));
  }
  EXPECT_EQ(names.size(), 5u);
}

}  // namespace
}  // namespace tentacle::detection
