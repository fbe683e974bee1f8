// The shared line and field reader: what every recording and log reader relies on.
#include "tentacle/textio/lines.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

namespace tentacle::textio {
namespace {

TEST(Lines, TrimDropsBlanksAndTheCarriageReturn) {
  EXPECT_EQ(Trim("  a b \t\r"), "a b");
  EXPECT_EQ(Trim("\t\r"), "");
  EXPECT_EQ(Trim("\ra"), "\ra");  // a CR is only a line ending at the end
}

TEST(Lines, SplitKeepsEmptyFieldsAndWhitespaceSplitDoesNot) {
  EXPECT_EQ(Split("", ',').size(), 1u);
  const auto fields = Split("a, b,,", ',');
  ASSERT_EQ(fields.size(), 4u);
  EXPECT_EQ(fields[1], " b");
  EXPECT_EQ(fields[3], "");
  EXPECT_TRUE(SplitWhitespace(" \t ").empty());
  const auto words = SplitWhitespace(" 12\t 3 ");
  ASSERT_EQ(words.size(), 2u);
  EXPECT_EQ(words[0], "12");
  EXPECT_EQ(words[1], "3");
}

TEST(Lines, NumbersAreParsedWholeOrNamedAsText) {
  double v = -1.0;
  EXPECT_EQ(ParseNumber(" +1.5e3 ", &v), NumberKind::kNumber);
  EXPECT_DOUBLE_EQ(v, 1500.0);
  for (const char* text : {"", "1.5V", "1,5", "0x10", "--1", "."}) {
    v = 7.0;
    EXPECT_EQ(ParseNumber(text, &v), NumberKind::kText) << text;
    EXPECT_EQ(v, 7.0) << text;
  }
  for (const char* text : {"inf", "-Infinity", "nan", "1e999", "-1e999"}) {
    EXPECT_EQ(ParseNumber(text, &v), NumberKind::kNonFinite) << text;
    EXPECT_FALSE(std::isfinite(v)) << text;
  }
  EXPECT_EQ(ParseNumber("1e-999", &v), NumberKind::kNumber);
  EXPECT_EQ(v, 0.0);
}

TEST(Lines, IntegersAreParsedWhole) {
  long v = 0;
  EXPECT_TRUE(ParseInteger("+42", &v));
  EXPECT_EQ(v, 42);
  EXPECT_TRUE(ParseInteger(" -7\r", &v));
  EXPECT_EQ(v, -7);
  for (const char* text : {"", "4.0", "1e3", "12a", "99999999999999999999999"}) {
    EXPECT_FALSE(ParseInteger(text, &v)) << text;
  }
}

TEST(Lines, XmlEscapeEscapesMarkupAndQuotes) {
  EXPECT_EQ(XmlEscape("a <b> & \"c\""), "a &lt;b&gt; &amp; &quot;c&quot;");
  EXPECT_EQ(XmlEscape("tentacle/emg/raw"), "tentacle/emg/raw");
  EXPECT_EQ(XmlEscape(""), "");
}

TEST(Lines, QuoteIsShortAndPrintable) {
  EXPECT_EQ(Quote("ab\x01"), "'ab?'");
  EXPECT_EQ(Quote("abcdef", 3), "'abc...'");
}

TEST(Lines, ReaderNumbersLinesAndStripsEndings) {
  LineReader reader(
      "\xEF\xBB\xBF"
      "a\r\n\nb\n");
  std::string_view line;
  ASSERT_TRUE(reader.Next(&line));
  EXPECT_EQ(line, "a");
  ASSERT_TRUE(reader.Next(&line));
  EXPECT_EQ(line, "");
  reader.NoteBlank();
  ASSERT_TRUE(reader.Next(&line));
  EXPECT_EQ(line, "b");
  reader.NoteBlank();  // only the first blank counts
  EXPECT_EQ(reader.number(), 3u);
  EXPECT_EQ(reader.first_blank(), 2u);
  EXPECT_FALSE(reader.Next(&line));  // the final '\n' starts no line
  LineReader last("x");
  ASSERT_TRUE(last.Next(&line));
  EXPECT_EQ(line, "x");
  EXPECT_FALSE(last.Next(&line));
}

TEST(Lines, WholeFileOrTheReason) {
  const std::string path = ::testing::TempDir() + "/textio_lines.txt";
  std::ofstream(path) << "1\n2\n";
  std::string text, error;
  ASSERT_TRUE(ReadWholeFile(path, &text, &error)) << error;
  EXPECT_EQ(text, "1\n2\n");
  EXPECT_FALSE(ReadWholeFile(path + ".missing", &text, &error));
  EXPECT_EQ(error, "cannot open: No such file or directory");
}

}  // namespace
}  // namespace tentacle::textio
