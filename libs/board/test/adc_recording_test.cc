// The replay parser: Simple Text Format and single-column CSV, every malformation an error that
// names the line, and the real recording of tests/data when the project has it.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tentacle/board/adc_recording.h"

namespace tentacle::board {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParseAdcRecording(text, "rec.txt");
  } catch (const RecordingError& error) {
    return error.what();
  }
  return "";
}

TEST(AdcRecording, SimpleTextFormat) {
  const AdcRecording r = ParseAdcRecording(
      "# Simple Text Format\n# Sampling Rate (Hz):= 1000.00\n# Resolution:= 12\n"
      "# Labels:= EMG\n2034\n2040\r\n4095\n0\n\n",
      "rec.txt");
  EXPECT_TRUE(r.simple_text_format);
  EXPECT_DOUBLE_EQ(r.sample_rate_hz, 1000.0);
  EXPECT_EQ(r.adc_bits, 12);
  EXPECT_EQ(r.counts, (std::vector<std::uint16_t>{2034, 2040, 4095, 0}));
}

TEST(AdcRecording, CsvWithAndWithoutHeader) {
  AdcRecording r = ParseAdcRecording("emg\n512\n513\n", "rec.csv");
  EXPECT_FALSE(r.simple_text_format);
  EXPECT_EQ(r.counts, (std::vector<std::uint16_t>{512, 513}));
  EXPECT_EQ(r.sample_rate_hz, 0.0);
  EXPECT_EQ(r.adc_bits, 0);
  r = ParseAdcRecording("7\n8", "rec.csv");
  EXPECT_EQ(r.counts, (std::vector<std::uint16_t>{7, 8}));
}

TEST(AdcRecording, ErrorsNameTheLine) {
  EXPECT_EQ(ErrorOf("# Simple Text Format\n# Resolution:= 10\n1024\n"),
            "rec.txt:3: count 1024 does not fit the stated 10-bit resolution");
  EXPECT_EQ(ErrorOf("1\n2.5\n"), "rec.txt:2: '2.5' is not an integer ADC count (one column only)");
  EXPECT_EQ(ErrorOf("1\n-3\n"), "rec.txt:2: count -3 is outside 0..65535");
  EXPECT_EQ(ErrorOf("1\n70000\n"), "rec.txt:2: count 70000 is outside 0..65535");
  EXPECT_EQ(ErrorOf("1\n\n2\n"), "rec.txt:2: blank line inside the data");
  EXPECT_EQ(ErrorOf("1,2\n"), "rec.txt:1: '1,2' is not an integer ADC count (one column only)");
  EXPECT_EQ(ErrorOf("a,b\n1\n"), "rec.txt:1: more than one column; only single-channel recordings");
  EXPECT_EQ(ErrorOf("1e3\n"), "rec.txt:1: '1e3' is not an integer ADC count (one column only)");
  EXPECT_EQ(ErrorOf("emg\nx\n"), "rec.txt:2: 'x' is not an integer ADC count (one column only)");
  EXPECT_EQ(ErrorOf("# Simple Text Format\n# Sampling Rate (Hz):= fast\n1\n"),
            "rec.txt:2: sampling rate 'fast' is not > 0");
  EXPECT_EQ(ErrorOf("# Simple Text Format\n# Resolution:= 20\n1\n"),
            "rec.txt:2: resolution '20' is not 1..16 bits");
  EXPECT_EQ(ErrorOf("# Simple Text Format\n# Labels:= EMG ECG\n1\n"),
            "rec.txt:2: more than one channel ('EMG ECG'); only single-channel recordings are "
            "replayed");
  EXPECT_EQ(ErrorOf("# Simple Text Format\n# no assignment\n1\n"),
            "rec.txt:2: header line without ':=': '# no assignment'");
  EXPECT_EQ(ErrorOf("# Simple Text Format\n1\n# Resolution:= 12\n"),
            "rec.txt:3: header line after the data started");
  EXPECT_EQ(ErrorOf("# comment\n1\n"),
            "rec.txt:1: '#' line in a CSV recording (a Simple Text Format file starts with "
            "'# Simple Text Format')");
  EXPECT_EQ(ErrorOf("# Simple Text Format\n# Resolution:= 12\n"), "rec.txt: no samples");
  EXPECT_EQ(ErrorOf(""), "rec.txt: no samples");
}

TEST(AdcRecording, MissingFile) {
  EXPECT_THROW(ReadAdcRecording("/nonexistent/recording.txt"), RecordingError);
}

TEST(AdcRecording, TheRealRecordingWhenPresent) {
  const std::string path = std::string(TENTACLE_SOURCE_DIR) + "/tests/data/biosppy-emg_1.txt";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " is not in the tree yet";
  const AdcRecording r = ReadAdcRecording(path);
  EXPECT_TRUE(r.simple_text_format);
  EXPECT_EQ(r.counts.size(), 63880u);
  EXPECT_DOUBLE_EQ(r.sample_rate_hz, 1000.0);
  EXPECT_EQ(r.adc_bits, 12);
  EXPECT_EQ(r.counts.front(), 2034);
}

}  // namespace
}  // namespace tentacle::board
