// Unit tests of the detector on irregular sample times, as the rig's motor state comes on a
// loaded machine: uniform +-0.4 ms jitter, real gaps of 5-30 ms in the bus time, and stalls
// after which the held-back reads come within one grid period. The same seeded signal is
// rendered at uniform and at irregular times (each kept sample carries the noise of its index),
// for the paper's rule (PaperRule(), constant speed) and the defaults (motion compensation, a
// wandering user) at the rig's 1 kHz. The detection must come within one sample of the uniform
// one (plus the reporting sample's own jitter); when the uniform one falls inside a gap or among
// the kBridgeSamples samples after it (the bridge waits for them), from the gap's length before
// it to one sample after the kBridgeSamples-th sample after the gap. Also: a gap is its average
// slope, no false contact on free coiling with gaps, a gap longer than max_gap_s restarts the
// motion, a time that does not increase advances nothing, and a non-finite one is invalid.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "synthetic_current.h"
#include "tentacle/detection/contact_detector.h"
#include "tentacle/detection/motor_log.h"

namespace tentacle::detection {
namespace {

using synthetic::ContactRiseMa;
using synthetic::MotionCurrentMa;
using synthetic::Sample;
using synthetic::Scenario;
using synthetic::Window;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The algorithm at 1 kHz samples on a 1 kHz grid (the rig's own 500 Hz is what
// detection_trials_test runs; the defaults test pins the default grid).
constexpr double kRateHz = 1000.0;
constexpr double kPeriodS = 1.0 / kRateHz;
constexpr double kStartS = 0.5;
constexpr double kContactS = 2.2;  // both rules are armed by then (1.2 s and 1.5 s)
constexpr double kDurationS = 3.0;
constexpr int kSamples = static_cast<int>(kDurationS * kRateHz);
constexpr double kJitterS = 0.4e-3;
constexpr double kRoundingS = 1e-9;

// Sample times at the nominal rate; NaN marks a sample that never came (a gap).
using Timing = std::vector<double>;

Timing Uniform() {
  Timing t(kSamples);
  for (int i = 0; i < kSamples; ++i) t[i] = i / kRateHz;
  return t;
}

Timing Jittered(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-kJitterS, kJitterS);
  Timing t = Uniform();
  for (int i = 1; i < kSamples; ++i) t[i] += jitter(rng);
  return t;
}

// A gap of `length_ms` after sample `after`: the interval to the next sample is length_ms.
void AddGap(Timing& t, int after, int length_ms) {
  for (int i = after + 1; i < after + length_ms && i < kSamples; ++i) t[i] = kNaN;
}

// Gaps of 5, 10, 20 and 30 ms at random places between `from_s` and `to_s`, `count` of them.
Timing WithRandomGaps(Timing t, std::uint32_t seed, double from_s, double to_s, int count) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> at(static_cast<int>(from_s * kRateHz),
                                        static_cast<int>(to_s * kRateHz));
  constexpr int kLengthsMs[] = {5, 10, 20, 30};
  for (int g = 0; g < count; ++g) AddGap(t, at(rng), kLengthsMs[g % 4]);
  return t;
}

// Stalls at random places: the n - 1 reads after sample k (n = 2..5) are held back and then
// made in a burst within 0.9 periods before sample k + n's nominal time, each stamped with its
// true, late bus time; sample k + n and the rest keep theirs.
Timing Stalls(std::uint32_t seed, int count) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> at(1, kSamples - 10);
  std::uniform_int_distribution<int> size(2, 5);
  Timing t = Uniform();
  for (int b = 0; b < count; ++b) {
    const int k = at(rng);
    const int n = size(rng);
    for (int j = 1; j < n; ++j) t[k + j] = t[k + n] - (n - j) * 0.9 * kPeriodS / n;
  }
  return t;
}

// The scenario's signal at the given times; every index draws its noise, kept or not, so the
// samples common to two timings differ only by where they lie in time.
std::vector<Sample> RenderAt(const Scenario& s, const Timing& times) {
  std::mt19937 rng(s.seed);
  std::normal_distribution<double> noise(0.0, s.noise_ma > 0.0 ? s.noise_ma : 1.0);
  std::vector<Sample> samples;
  samples.reserve(times.size());
  for (const double t : times) {
    const double n = s.noise_ma > 0.0 ? noise(rng) : 0.0;
    if (std::isnan(t)) continue;
    double current = s.current_ma(t) + n;
    if (s.quantize) {
      current = std::round(current / synthetic::kCurrentStepMa) * synthetic::kCurrentStepMa;
    }
    samples.push_back({t, current, s.velocity_rad_s(t)});
  }
  return samples;
}

using synthetic::Detect;

// Constant speed, contact at kContactS rising 1 A/s: the paper's case.
Scenario SteadyMotion(std::uint32_t seed, bool contact) {
  Scenario s;
  s.seed = seed;
  s.rate_hz = kRateHz;
  s.duration_s = kDurationS;
  s.current_ma = [contact](double t) {
    return MotionCurrentMa(t, kStartS) + (contact ? ContactRiseMa(t, kContactS, 1000.0) : 0.0);
  };
  s.velocity_rad_s = [](double t) { return Window(t, kStartS, 1e9, 1.0); };
  return s;
}

// A user whose speed wanders around 3 rad/s; the current follows it through friction and
// inertia (the rig's case, for motion compensation).
Scenario WanderingUser(std::uint32_t seed, bool contact) {
  return synthetic::WanderingUser(seed, contact, kStartS, kContactS, kDurationS, kRateHz);
}

// `config` on a kRateHz grid.
ContactDetectorConfig OnTheGrid(ContactDetectorConfig config) {
  config.sample_rate_hz = kRateHz;
  return config;
}

struct Rule {
  const char* name;
  ContactDetectorConfig config;
  Scenario (*scenario)(std::uint32_t, bool);
};

std::vector<Rule> Rules() {
  return {{"paper rule", OnTheGrid(PaperRule()), &SteadyMotion},
          {"defaults", OnTheGrid(ContactDetectorConfig{}), &WanderingUser}};
}

// The kept sample times, in order.
std::vector<double> Kept(const Timing& times) {
  std::vector<double> kept;
  for (const double t : times) {
    if (!std::isnan(t)) kept.push_back(t);
  }
  return kept;
}

// Where the uniform detection `t_s` lies relative to the gaps of an irregular timing (gaps:
// consecutive samples more than kGapPeriods apart).
struct GapAround {
  enum Kind { kAway, kAfter, kInside } kind = kAway;
  double length_s = 0.0;   // kInside: the gap's length
  double bridged_s = 0.0;  // kInside: time of its kBridgeSamples-th sample after it
};

// kInside: from after the gap's last sample before it to its kBridgeSamples-th sample after it
// (the bridge waits for those). kAfter: a gap ended within the low-pass's memory, 1 / (2 pi fc),
// before `t_s`: the slope there is made of other noise (fewer readings) than in the uniform run.
GapAround FindGapAround(const std::vector<double>& kept, double t_s, double cutoff_hz) {
  const double memory_s = 1.0 / (2.0 * M_PI * cutoff_hz);
  GapAround around;
  for (std::size_t i = 1; i < kept.size(); ++i) {
    if (kept[i] - kept[i - 1] <= kGapPeriods * kPeriodS) continue;
    const std::size_t last = std::min(i + kBridgeSamples, kept.size() - 1);
    if (kept[i - 1] < t_s && t_s <= kept[last]) {
      around.kind = GapAround::kInside;
      around.length_s = kept[i] - kept[i - 1];
      around.bridged_s = kept[last];
      return around;
    }
    if (kept[last] < t_s && t_s <= kept[last] + memory_s) around.kind = GapAround::kAfter;
  }
  return around;
}

// Compares the detection on `irregular(seed)` with the uniform one, for both rules over 20
// seeds: away from gaps within one sample (plus `jitter_s`, the reporting sample's own offset),
// within two after a gap in the low-pass's memory, and inside a gap from the gap's length before
// the uniform one to one sample after the bridge. Prints what it measured.
template <typename MakeTiming>
void ExpectSameDetections(const char* what, double jitter_s, MakeTiming irregular) {
  for (const Rule& rule : Rules()) {
    int counts[3] = {0, 0, 0};
    double max_away_s = 0.0;       // |detection - uniform| away from gaps
    double max_after_s = 0.0;      // the same after a gap in the filter's memory
    double max_early_s = 0.0;      // inside a gap: before the uniform detection
    double max_after_gap_s = 0.0;  // inside a gap: after the gap's first sample after it
    for (std::uint32_t seed = 1; seed <= 20; ++seed) {
      const Scenario s = rule.scenario(seed, true);
      const auto uniform = Detect(rule.config, RenderAt(s, Uniform()));
      ASSERT_EQ(uniform.size(), 1u) << rule.name << ", seed " << seed;
      ASSERT_GT(uniform[0].t_s, kContactS) << rule.name << ", seed " << seed;
      const Timing times = irregular(seed);
      const auto detections = Detect(rule.config, RenderAt(s, times));
      ASSERT_EQ(detections.size(), 1u) << what << ", " << rule.name << ", seed " << seed;
      const double t_u = uniform[0].t_s;
      const double t_i = detections[0].t_s;
      const GapAround gap = FindGapAround(Kept(times), t_u, rule.config.cutoff_hz);
      ++counts[gap.kind];
      const std::string where =
          std::string(what) + ", " + rule.name + ", seed " + std::to_string(seed);
      switch (gap.kind) {
        case GapAround::kAway:
          EXPECT_NEAR(t_i, t_u, kPeriodS + jitter_s + kRoundingS) << where;
          max_away_s = std::max(max_away_s, std::fabs(t_i - t_u));
          break;
        case GapAround::kAfter:
          EXPECT_NEAR(t_i, t_u, 2.0 * kPeriodS + jitter_s + kRoundingS) << where;
          max_after_s = std::max(max_after_s, std::fabs(t_i - t_u));
          break;
        case GapAround::kInside:
          EXPECT_GE(t_i, t_u - gap.length_s - kPeriodS - kRoundingS) << where;
          EXPECT_LE(t_i, gap.bridged_s + kPeriodS + jitter_s + kRoundingS) << where;
          max_early_s = std::max(max_early_s, t_u - t_i);
          max_after_gap_s =
              std::max(max_after_gap_s, t_i - (gap.bridged_s - kBridgeSamples * kPeriodS));
          break;
      }
    }
    std::printf(
        "%s, %s: %d away from gaps, |detection - uniform| <= %.2f ms; %d after a gap, <= %.2f "
        "ms; %d inside a gap, <= %.1f ms before uniform and <= %.1f ms after the gap's end\n",
        what, rule.name, counts[0], 1e3 * max_away_s, counts[1], 1e3 * max_after_s, counts[2],
        1e3 * max_early_s, 1e3 * max_after_gap_s);
  }
}

TEST(IrregularSampling, JitteredTimesDetectAsTheUniformOnes) {
  ExpectSameDetections("jitter +-0.4 ms", kJitterS,
                       [](std::uint32_t seed) { return Jittered(seed); });
}

TEST(IrregularSampling, GapsDetectAsTheUniformOnes) {
  // Twelve gaps of 5-30 ms over the whole motion (settling, baseline, armed, the ramp), plus a
  // 20 ms one on the contact itself, so some detections fall inside a gap.
  ExpectSameDetections("gaps 5-30 ms", 0.0, [](std::uint32_t seed) {
    Timing t = WithRandomGaps(Uniform(), seed, kStartS, kDurationS - 0.1, 12);
    AddGap(t, static_cast<int>((kContactS + 0.002 * (seed % 10)) * kRateHz), 20);
    return t;
  });
}

TEST(IrregularSampling, StallsWithBurstsDetectAsTheUniformOnes) {
  // 100 stalls of 1-4 ms, each followed by its held-back reads within one grid period.
  // The reporting sample may be one of a burst, up to 0.9 periods before its nominal time.
  ExpectSameDetections("stalls and bursts", 0.9 * kPeriodS,
                       [](std::uint32_t seed) { return Stalls(seed, 100); });
}

TEST(IrregularSampling, UniformAndJitteredInputStepOnePointPerSample) {
  // The design's premise: the grid adds no steps of its own while the samples keep their rate.
  for (const Timing& times : {Uniform(), Jittered(3)}) {
    ContactDetector detector{OnTheGrid(ContactDetectorConfig{})};
    for (const Sample& s : RenderAt(SteadyMotion(3, true), times)) {
      detector.Update(s.t_s, s.current_ma, s.velocity_rad_s);
    }
    EXPECT_EQ(detector.grid_steps(), kSamples);
    EXPECT_EQ(detector.gaps(), 0);
  }
}

TEST(IrregularSampling, AGapIsItsAverageSlope) {
  // A noiseless 300 mA/s rise with 5-30 ms gaps in it: across each gap the slope stays the
  // rise's (counted in samples, a 30 ms gap would be a 9 mA step, 2.6 A/s through the 15 Hz
  // low-pass); and bunched reads (a stall, then a burst) neither.
  Scenario s = SteadyMotion(1, false);
  s.noise_ma = 0.0;
  s.quantize = false;
  s.current_ma = [](double t) { return 60.0 + (t > 1.0 ? 300.0 * (t - 1.0) : 0.0); };
  Timing gaps = Uniform();
  AddGap(gaps, 1300, 5);
  AddGap(gaps, 1400, 10);
  AddGap(gaps, 1500, 20);
  AddGap(gaps, 1600, 30);
  for (const Timing& times : {gaps, Stalls(9, 40)}) {
    ContactDetector detector{OnTheGrid(PaperRule())};
    double min_slope = 1e9;
    double max_slope = -1e9;
    for (const Sample& sample : RenderAt(s, times)) {
      detector.Update(sample.t_s, sample.current_ma, sample.velocity_rad_s);
      if (sample.t_s > 1.25) {  // past the low-pass's response to the start of the rise
        min_slope = std::min(min_slope, detector.slope_ma_s());
        max_slope = std::max(max_slope, detector.slope_ma_s());
      }
    }
    EXPECT_NEAR(min_slope, 300.0, 3.0);
    EXPECT_NEAR(max_slope, 300.0, 3.0);
    EXPECT_EQ(detector.phase(), Phase::kArmed) << "a constant slope is the baseline's mean";
  }
}

TEST(IrregularSampling, NoFalseContactOnFreeCoilingWithGaps) {
  // No object, 50 seeds, twelve gaps of 5-30 ms per 2.5 s motion at random places (about five
  // a second), both rules on both the steady and the wandering motion.
  for (const Rule& rule : Rules()) {
    for (auto* scenario : {&SteadyMotion, &WanderingUser}) {
      if (scenario == &WanderingUser && !rule.config.motion_compensation) continue;
      int false_contacts = 0;
      int uniform_false = 0;
      for (std::uint32_t seed = 1; seed <= 50; ++seed) {
        const Scenario s = scenario(seed, false);
        uniform_false += static_cast<int>(Detect(rule.config, RenderAt(s, Uniform())).size());
        const Timing times = WithRandomGaps(Uniform(), 1000 + seed, kStartS, kDurationS, 12);
        const auto detections = Detect(rule.config, RenderAt(s, times));
        false_contacts += static_cast<int>(detections.size());
        EXPECT_TRUE(detections.empty())
            << rule.name << ", seed " << seed << ": at " << detections.front().t_s;
      }
      std::printf("free coiling, %s, %s motion: %d false contacts with gaps (%d uniform)\n",
                  rule.name, scenario == &SteadyMotion ? "steady" : "wandering", false_contacts,
                  uniform_false);
    }
  }
}

TEST(IrregularSampling, AGapLongerThanMaxGapRestartsTheMotion) {
  const ContactDetectorConfig config = OnTheGrid({});  // max_gap_s 0.25
  for (const double gap_s : {0.2, 0.3}) {
    ContactDetector detector(config);
    const auto samples = RenderAt(SteadyMotion(5, false), Uniform());
    std::size_t i = 0;
    for (; samples[i].t_s < 1.8; ++i) {
      detector.Update(samples[i].t_s, samples[i].current_ma, samples[i].velocity_rad_s);
    }
    ASSERT_EQ(detector.phase(), Phase::kArmed);
    const std::int64_t steps = detector.grid_steps();
    const double t_s = samples[i - 1].t_s + gap_s;
    detector.Update(t_s, 90.0, 1.0);
    if (gap_s < config.max_gap_s) {
      // Bridged: the motion goes on, time has passed on the grid (it waits for the bridge's
      // kBridgeSamples medians, so not the whole gap yet).
      EXPECT_EQ(detector.gaps(), 0);
      EXPECT_EQ(detector.motions(), 1);
      EXPECT_EQ(detector.phase(), Phase::kArmed);
      for (int k = 1; k <= static_cast<int>(kBridgeSamples); ++k) {
        detector.Update(t_s + k * kPeriodS, 90.0, 1.0);
      }
      EXPECT_NEAR(static_cast<double>(detector.grid_steps() - steps),
                  (gap_s + kBridgeSamples * kPeriodS) * kRateHz, 3.0);
    } else {
      // Stale: re-primed on this reading, a new motion from here with its own settling.
      EXPECT_EQ(detector.gaps(), 1);
      EXPECT_EQ(detector.motions(), 2);
      EXPECT_EQ(detector.phase(), Phase::kSettling);
      EXPECT_DOUBLE_EQ(detector.filtered_ma(), 90.0);
      EXPECT_EQ(detector.grid_steps(), steps + 1);
      EXPECT_TRUE(std::isnan(detector.threshold_ma_s()));
    }
  }
  // A contact right after the restart is not judged before a new baseline: the data before the
  // gap do not arm the new motion.
  ContactDetector detector(config);
  for (int i = 0; i < 1800; ++i) detector.Update(i / kRateHz, 60.0, 1.0);
  ASSERT_EQ(detector.phase(), Phase::kArmed);
  for (int i = 0; i < 500; ++i) {
    const double t_s = 1.8 + 0.3 + i / kRateHz;
    EXPECT_FALSE(detector.Update(t_s, 60.0 + 2000.0 * i / kRateHz, 1.0)) << t_s;
  }
  // A clock step back by more than max_gap_s restarts too.
  detector.Update(1.0, 60.0, 1.0);
  EXPECT_EQ(detector.gaps(), 2);
  EXPECT_EQ(detector.motions(), 3);
}

TEST(IrregularSampling, ATimeThatDoesNotIncreaseAdvancesNothing) {
  ContactDetector detector{OnTheGrid(ContactDetectorConfig{})};
  for (int i = 0; i <= 900; ++i) detector.Update(i / kRateHz, 60.0 + (i % 7), 1.0);
  ASSERT_EQ(detector.phase(), Phase::kBaseline);  // 0.6 s settled, 0.3 s of the 0.4 s baseline
  const std::int64_t steps = detector.grid_steps();
  const double filtered = detector.filtered_ma();
  const double slope = detector.slope_ma_s();
  const int baseline = detector.baseline_samples();
  // The same time again and an earlier one (within max_gap_s), with a wild current.
  for (const double t_s : {0.900, 0.900, 0.890, 0.700}) {
    EXPECT_FALSE(detector.Update(t_s, 5000.0, 1.0));
    EXPECT_EQ(detector.grid_steps(), steps) << t_s;
    EXPECT_EQ(detector.filtered_ma(), filtered) << t_s;
    EXPECT_EQ(detector.slope_ma_s(), slope) << t_s;
    EXPECT_EQ(detector.phase(), Phase::kBaseline) << t_s;
    EXPECT_EQ(detector.baseline_samples(), baseline) << t_s;
  }
  EXPECT_EQ(detector.gaps(), 0);
  EXPECT_EQ(detector.invalid_samples(), 0);
  // The motion bookkeeping still sees such a sample: a stop at an old time ends the motion.
  detector.Update(0.900, 60.0, 0.0);
  EXPECT_EQ(detector.phase(), Phase::kIdle);
  EXPECT_EQ(detector.grid_steps(), steps);
  // Time then goes on from the latest time seen, not from the earlier ones.
  detector.Update(0.901, 60.0, 1.0);
  EXPECT_EQ(detector.grid_steps(), steps + 1);
}

TEST(IrregularSampling, ANonFiniteTimeIsAnInvalidSample) {
  ContactDetector detector{OnTheGrid(ContactDetectorConfig{})};
  for (int i = 0; i < 100; ++i) detector.Update(i / kRateHz, 60.0, 1.0);
  const std::int64_t steps = detector.grid_steps();
  for (const double t_s :
       {kNaN, std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()}) {
    EXPECT_FALSE(detector.Update(t_s, 60.0, 1.0));
  }
  EXPECT_EQ(detector.invalid_samples(), 3);
  EXPECT_EQ(detector.grid_steps(), steps);
  EXPECT_EQ(detector.gaps(), 0);
  EXPECT_EQ(detector.motions(), 1);
  detector.Update(0.100, 60.0, 1.0);
  EXPECT_EQ(detector.grid_steps(), steps + 1);
}

TEST(IrregularSampling, DetectInLogUsesTheRowsTimes) {
  // The offline path: a log with gaps gives the detection the same log without them gives.
  const Scenario s = SteadyMotion(4, true);
  MotorLog uniform_log, gap_log;
  uniform_log.has_velocity = gap_log.has_velocity = true;
  Timing gaps = Uniform();
  AddGap(gaps, 1700, 30);
  AddGap(gaps, 1900, 20);
  for (const Sample& x : RenderAt(s, Uniform())) {
    uniform_log.rows.push_back({x.t_s, x.current_ma, x.velocity_rad_s, x.velocity_rad_s, 0});
  }
  for (const Sample& x : RenderAt(s, gaps)) {
    gap_log.rows.push_back({x.t_s, x.current_ma, x.velocity_rad_s, x.velocity_rad_s, 0});
  }
  const auto expected = DetectInLog(uniform_log, OnTheGrid(PaperRule()));
  const auto detections = DetectInLog(gap_log, OnTheGrid(PaperRule()));
  ASSERT_EQ(expected.size(), 1u);
  ASSERT_EQ(detections.size(), 1u);
  EXPECT_NEAR(detections[0].t_s, expected[0].t_s, kPeriodS + kRoundingS);
}

}  // namespace
}  // namespace tentacle::detection
