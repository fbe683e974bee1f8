// Unit tests of the motor-log CSV reader: column order, optional velocity, tolerated decoration
// (comments, CRLF, quotes, spaces), every rejected input naming its line, the sample timing and
// running the detector over a log.
#include <gtest/gtest.h>

#include <cstdio>
#include <sstream>
#include <string>

#include "synthetic_current.h"
#include "tentacle/detection/motor_log.h"

namespace tentacle::detection {
namespace {

MotorLog Parse(const std::string& text) {
  std::istringstream in(text);
  return ParseMotorLogCsv(in, "log.csv");
}

// The message of the error `text` raises, or "" when it parses.
std::string ErrorOf(const std::string& text) {
  try {
    Parse(text);
  } catch (const MotorLogError& e) {
    return e.what();
  }
  return "";
}

TEST(MotorLogCsv, ReadsColumnsInAnyOrderAndIgnoresExtras) {
  const MotorLog log = Parse(
      "position,velocity,current_ma,t_s\n"
      "10,0.5,61.9,0.000\n"
      "11,0.5,64.6,0.002\n");
  ASSERT_EQ(log.rows.size(), 2u);
  EXPECT_TRUE(log.has_velocity);
  EXPECT_DOUBLE_EQ(log.rows[1].t_s, 0.002);
  EXPECT_DOUBLE_EQ(log.rows[1].current_ma, 64.6);
  EXPECT_DOUBLE_EQ(log.rows[1].velocity_rad_s, 0.5);
  EXPECT_EQ(log.rows[0].line, 2);
  EXPECT_EQ(log.rows[1].line, 3);
}

TEST(MotorLogCsv, VelocityIsOptional) {
  const MotorLog log = Parse("t_s,current_ma\n0,60\n0.002,61\n");
  EXPECT_FALSE(log.has_velocity);
  ASSERT_EQ(log.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(log.rows[0].velocity_rad_s, 0.0);
}

TEST(MotorLogCsv, ToleratesCommentsBlankLinesCrlfQuotesAndSpaces) {
  const MotorLog log = Parse(
      "# recorded on rig 2\r\n"
      "\r\n"
      "\"t_s\", \"current_ma\" ,velocity\r\n"
      " 0.000 , 60.0 , 1\r\n"
      "\n"
      "# a note in the middle\n"
      "\"0.002\",61.5,1\n");
  ASSERT_EQ(log.rows.size(), 2u);
  EXPECT_DOUBLE_EQ(log.rows[1].current_ma, 61.5);
  EXPECT_EQ(log.rows[1].line, 7);
}

TEST(MotorLogCsv, RejectsBadInputNamingTheLine) {
  struct Case {
    const char* text;
    const char* expected;  // a fragment of the message, which always starts "log.csv:<line>:"
    int line;
  };
  const Case cases[] = {
      {"", "no CSV header", 1},
      {"# only a comment\n", "no CSV header", 1},
      {"t_s,current_ma\n", "no data rows", 1},
      {"time,current_ma\n0,1\n", "no 't_s' column", 1},
      {"t_s,current\n0,1\n", "no 'current_ma' column", 1},
      {"t_s,current_ma,t_s\n0,1,2\n", "'t_s' appears twice", 1},
      {"t_s;current_ma\n0;1\n", "';'-separated", 1},
      {"t_s\tcurrent_ma\n0\t1\n", "tab-separated", 1},
      {"[{\"t_s\": 0, \"current_ma\": 1}]\n", "JSON", 1},
      {"t_s,current_ma\x01\x02\n", "binary", 1},
      {"t_s,current_ma\n0,60\n0.002,abc\n", "current_ma 'abc' is not a number", 3},
      {"t_s,current_ma\n0,60\n0.002,61x\n", "current_ma '61x' is not a number", 3},
      {"t_s,current_ma\n0,60\n0.002,\n", "current_ma is empty", 3},
      {"t_s,current_ma\n0,60\n\n0.002,nan\n", "current_ma is NaN", 4},
      {"t_s,current_ma\n0,60\n0.002,NaN\n", "current_ma is NaN", 3},
      {"t_s,current_ma\n0,60\n0.002,inf\n", "not finite", 3},
      {"t_s,current_ma\n0,60\n0.002,1e999\n", "not finite", 3},
      {"t_s,current_ma,velocity\n0,60,1\n0.002,61,nan\n", "velocity is NaN", 3},
      {"t_s,current_ma\nnan,60\n", "t_s is NaN", 2},
      {"t_s,current_ma\n0,60\n0.004,61\n0.002,62\n", "t_s 0.002 does not increase (line 3", 4},
      {"t_s,current_ma\n0,60\n0,61\n", "does not increase", 3},
      {"t_s,current_ma\n0,60\n0.002,61,5\n", "3 fields, but the header has 2", 3},
      {"t_s,current_ma\n0,60\n0.002\n", "1 fields, but the header has 2", 3},
  };
  for (const Case& test : cases) {
    const std::string error = ErrorOf(test.text);
    const std::string prefix = "log.csv:" + std::to_string(test.line) + ": ";
    EXPECT_EQ(error.rfind(prefix, 0), 0u) << "'" << test.text << "' -> '" << error << "'";
    EXPECT_NE(error.find(test.expected), std::string::npos)
        << "'" << test.text << "' -> '" << error << "'";
  }
}

TEST(MotorLogCsv, ErrorCarriesTheLineNumber) {
  try {
    Parse("t_s,current_ma\n0,60\n0.002,61\n0.004,oops\n");
    FAIL() << "accepted a bad number";
  } catch (const MotorLogError& e) {
    EXPECT_EQ(e.line(), 4);
  }
}

TEST(MotorLogCsv, MissingFileIsAnErrorNamingIt) {
  const std::string path = "/nonexistent/dir/motor.csv";
  try {
    ReadMotorLogCsv(path);
    FAIL() << "opened a missing file";
  } catch (const MotorLogError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": cannot be opened", 0), 0u) << e.what();
    EXPECT_EQ(e.line(), 0);
    EXPECT_NE(std::string(e.what()).find("cannot be opened"), std::string::npos) << e.what();
  }
}

TEST(MotorLogCsv, ReadsAFile) {
  const std::string path = ::testing::TempDir() + "motor_log_test.csv";
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("t_s,current_ma\n0,60\n0.002,61\n", f);
    std::fclose(f);
  }
  EXPECT_EQ(ReadMotorLogCsv(path).rows.size(), 2u);
  std::remove(path.c_str());
}

TEST(SampleTiming, RateFromTheMedianIntervalDespiteAGap) {
  std::ostringstream csv;
  csv << "t_s,current_ma\n";
  double t = 0.0;
  for (int i = 0; i < 100; ++i) {
    t += i == 50 ? 0.010 : 0.002;  // one 10 ms gap in a 500 Hz log
    csv << t << ",60\n";
  }
  const MotorLog log = Parse(csv.str());
  const SampleTiming timing = EstimateTiming(log, "log.csv");
  EXPECT_NEAR(timing.rate_hz, 500.0, 1e-6);
  EXPECT_NEAR(timing.median_dt_s, 0.002, 1e-12);
  EXPECT_NEAR(timing.max_dt_s, 0.010, 1e-12);
  EXPECT_EQ(timing.irregular_intervals, 1);
}

TEST(SampleTiming, OneRowIsNotEnough) {
  const MotorLog log = Parse("t_s,current_ma\n0,60\n");
  EXPECT_THROW(EstimateTiming(log, "log.csv"), MotorLogError);
}

TEST(DetectInLog, MatchesTheDetectorAndTreatsAVelocityFreeLogAsOneMotion) {
  synthetic::Scenario s;
  s.seed = 91;
  s.current_ma = [](double t) {
    return synthetic::MotionCurrentMa(t, 0.5) + synthetic::ContactRiseMa(t, 2.0, 1000.0);
  };
  s.velocity_rad_s = [](double t) { return synthetic::Window(t, 0.5, 1e9, 1.0); };
  MotorLog log;
  log.has_velocity = true;
  for (const auto& sample : synthetic::Render(s)) {
    log.rows.push_back({sample.t_s, sample.current_ma, sample.velocity_rad_s, 0});
  }
  // The paper's rule on the 500 Hz grid of the synthetic log (the figures below are its).
  ContactDetectorConfig config = PaperRule();
  config.sample_rate_hz = 500.0;
  LogRunSummary summary;
  const auto with_velocity = DetectInLog(log, config, &summary);
  ASSERT_EQ(with_velocity.size(), 1u);
  EXPECT_EQ(summary.motions, 1);
  EXPECT_EQ(summary.armed_motions, 1);
  EXPECT_EQ(summary.invalid_samples, 0);
  EXPECT_EQ(summary.gaps, 0);
  EXPECT_GT(with_velocity[0].t_s, 2.0);
  EXPECT_LT(with_velocity[0].t_s, 2.128);
  EXPECT_DOUBLE_EQ(with_velocity[0].motion_start_s, 0.5);

  // Without velocity the log is one motion from its first row; cut it at the motion start so the
  // start transient falls in the settling time, as it does when the velocity is known.
  MotorLog no_velocity;
  for (const auto& row : log.rows) {
    if (row.t_s >= 0.5) no_velocity.rows.push_back(row);
  }
  const auto without_velocity = DetectInLog(no_velocity, config);
  ASSERT_EQ(without_velocity.size(), 1u);
  EXPECT_DOUBLE_EQ(without_velocity[0].motion_start_s, no_velocity.rows.front().t_s);
  EXPECT_DOUBLE_EQ(without_velocity[0].t_s, with_velocity[0].t_s);
}

}  // namespace
}  // namespace tentacle::detection
