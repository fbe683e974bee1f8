// Unit tests of the recording reader: both formats, header and time-column handling, and an
// error naming the line for every kind of bad input; also reads the real recording in
// tests/data.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "tentacle/emg/recording_reader.h"

namespace tentacle::emg {
namespace {

std::string ErrorOf(const std::string& text, RecordingFormat format = RecordingFormat::kAuto) {
  try {
    ParseRecording(text, "rec", format);
  } catch (const RecordingError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(RecordingReader, ReadsTheRealSimpleTextRecording) {
  const Recording r =
      ReadRecording(std::string(TENTACLE_SOURCE_DIR) + "/tests/data/biosppy-emg_1.txt");
  EXPECT_EQ(r.format, RecordingFormat::kSimpleText);
  EXPECT_DOUBLE_EQ(r.sample_rate_hz, 1000.0);
  EXPECT_EQ(r.rate_origin, "line 2");
  ASSERT_EQ(r.samples.size(), 63880u);
  EXPECT_TRUE(r.times_s.empty());
  EXPECT_EQ(r.samples[0], 2034.0);
  EXPECT_EQ(r.samples[3], 2011.0);
  EXPECT_EQ(r.samples[63879], 2035.0);
  EXPECT_EQ(r.samples[63878], 2051.0);
}

TEST(RecordingReader, SimpleTextWithoutRateAndWithComments) {
  const Recording r = ParseRecording(
      "# Simple Text Format\n# a free comment\n# Labels:= EMG\n"
      "1\n-2\n3.5\n\n\n",
      "rec");
  EXPECT_EQ(r.sample_rate_hz, 0.0);
  EXPECT_TRUE(r.rate_origin.empty());
  EXPECT_EQ(r.samples, (std::vector<double>{1.0, -2.0, 3.5}));
}

TEST(RecordingReader, CsvSingleColumnWithAndWithoutHeader) {
  EXPECT_EQ(ParseRecording("1\n2\n3\n", "rec").samples, (std::vector<double>{1, 2, 3}));
  const Recording with_header = ParseRecording("emg\n1\n+2\n3e2\n", "rec");
  EXPECT_EQ(with_header.samples, (std::vector<double>{1, 2, 300}));
  EXPECT_EQ(with_header.format, RecordingFormat::kCsv);
  EXPECT_EQ(with_header.sample_rate_hz, 0.0);
  // Windows line ends, a byte order mark, spaces around the value, trailing blank lines.
  EXPECT_EQ(ParseRecording("\xEF\xBB\xBFvalue\r\n 1 \r\n\t2\r\n\r\n", "rec").samples,
            (std::vector<double>{1, 2}));
}

TEST(RecordingReader, CsvTimeValueGivesTheRate) {
  const Recording r = ParseRecording("time,value\n0.000,10\n0.001,11\n0.002,12\n0.003,13\n", "rec");
  EXPECT_EQ(r.samples, (std::vector<double>{10, 11, 12, 13}));
  EXPECT_EQ(r.times_s, (std::vector<double>{0.0, 0.001, 0.002, 0.003}));
  EXPECT_NEAR(r.sample_rate_hz, 1000.0, 1e-9);
  EXPECT_EQ(r.rate_origin, "the time column");
  // Without a header, too; steps rounded to the printed precision still pass.
  const Recording rounded = ParseRecording("5.00000,1\n5.00033,2\n5.00067,3\n5.00100,4\n", "rec");
  EXPECT_NEAR(rounded.sample_rate_hz, 3000.0, 1e-6);
}

TEST(RecordingReader, EveryBadInputNamesTheLine) {
  struct Case {
    std::string text;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {"", "rec: empty file"},
      {"value\n", "rec: no samples"},
      {"1\n2\nabc\n4\n", "rec:3: value 'abc' is not a number"},
      {"1\n2\n3\nNaN\n", "rec:4: value 'NaN' is not a finite number"},
      {"1\ninf\n", "rec:2: value 'inf' is not a finite number"},
      {"1\n-Infinity\n", "rec:2: value '-Infinity' is not a finite number"},
      {"1\n2,3\n", "rec:2: 2 fields, expected 1 (value)"},
      {"t,v\n0,1\n0.001\n", "rec:3: 1 fields, expected 2 (time,value)"},
      {"1,2,3\n", "rec:1: 3 comma-separated fields"},
      {"t,v\n0,1\n0.001,x\n", "rec:3: field 2 (value) 'x' is not a number"},
      {"t,v\n0,1\nnan,1\n", "rec:3: field 1 (time) 'nan' is not a finite number"},
      {"1\n2\n\n3\n", "rec:3: blank line inside the data"},
      {"1,\n", "rec:1: field 2 (value) '' is not a number"},
      {"0,1\n0.001,2\n0.001,3\n", "rec:3: time 0.001 s does not increase"},
      {"0,1\n0.001,2\n0.002,3\n0.010,4\n0.011,5\n", "rec:4: time step 0.008 s differs"},
      {"1\n2\n# comment\n", "rec:3: value '# comment' is not a number"},
      {"# Some Other Format\n1\n", "rec:1: unknown format"},
      {std::string("1\n2\0\n", 5), "rec:2: binary data"},
      {"# Simple Text Format\n# Sampling Rate (Hz):= fast\n1\n",
       "rec:2: sampling rate 'fast' is not a positive number"},
      {"# Simple Text Format\n# Sampling Rate (Hz):= -5\n1\n", "rec:2: sampling rate '-5'"},
      {"# Simple Text Format\n# Labels:= EMG1\tEMG2\n1\t2\n", "rec:2: 2 channels"},
      {"# Simple Text Format\n1\n2 3\n", "rec:3: 2 values on the line"},
      {"# Simple Text Format\n1\nx\n", "rec:3: value 'x' is not a number"},
      {"# Simple Text Format\n1\nnan\n", "rec:3: value 'nan' is not a finite number"},
      {"# Simple Text Format\n1\n# late\n", "rec:3: '#' line after the first sample"},
      {"# Simple Text Format\n# Labels:= EMG\n", "rec: no samples after the header"},
  };
  for (const Case& c : cases) {
    const std::string error = ErrorOf(c.text);
    EXPECT_EQ(error.rfind(c.expected, 0), 0u) << "input " << c.text << "\n  gave: " << error;
  }
}

TEST(RecordingReader, ForcedFormatIsChecked) {
  EXPECT_EQ(ErrorOf("1\n2\n", RecordingFormat::kSimpleText).rfind("rec:1: expected the Simple", 0),
            0u);
  // A Simple Text file forced through the CSV parser: line 1 is taken as a header, line 2 fails.
  EXPECT_EQ(ErrorOf("# Simple Text Format\n# Sampling Rate (Hz):= 1000\n1\n", RecordingFormat::kCsv)
                .rfind("rec:2:", 0),
            0u);
  EXPECT_EQ(ParseRecordingFormat("stf"), RecordingFormat::kSimpleText);
  EXPECT_EQ(ParseRecordingFormat("csv"), RecordingFormat::kCsv);
  EXPECT_EQ(ParseRecordingFormat("auto"), RecordingFormat::kAuto);
  EXPECT_FALSE(ParseRecordingFormat("edf").has_value());
}

TEST(RecordingReader, MissingFileAndDirectoryAreErrors) {
  try {
    ReadRecording("/nonexistent/emg.csv");
    FAIL() << "no error";
  } catch (const RecordingError& e) {
    EXPECT_EQ(std::string(e.what()),
              "/nonexistent/emg.csv: cannot open: No such file or directory");
  }
  EXPECT_THROW(ReadRecording("/"), RecordingError);
}

}  // namespace
}  // namespace tentacle::emg
