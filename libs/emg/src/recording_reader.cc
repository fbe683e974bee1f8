// Strict CSV and Simple Text Format parsers.
#include "tentacle/emg/recording_reader.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "tentacle/textio/lines.h"

namespace tentacle::emg {

namespace {

constexpr std::string_view kStfMagic = "# Simple Text Format";
constexpr std::string_view kStfRateKey = "Sampling Rate (Hz)";
constexpr std::size_t kMaxQuoted = 40;  // characters of a bad field quoted in a message

std::string Number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

using textio::LineReader;
using textio::NumberKind;
using textio::ParseNumber;
using textio::Split;
using textio::SplitWhitespace;
using textio::Trim;

std::string Quote(std::string_view s) { return textio::Quote(s, kMaxQuoted); }

class Parser {
 public:
  Parser(std::string_view text, std::string source) : lines_(text), source_(std::move(source)) {}

  [[noreturn]] void Fail(const std::string& problem) const {
    throw RecordingError(source_ + ":" + std::to_string(lines_.number()) + ": " + problem);
  }
  [[noreturn]] void FailAt(std::size_t line, const std::string& problem) const {
    throw RecordingError(source_ + ":" + std::to_string(line) + ": " + problem);
  }
  [[noreturn]] void FailWhole(const std::string& problem) const {
    throw RecordingError(source_ + ": " + problem);
  }

  // The next line; false at the end. A NUL byte means this is not a text recording at all.
  bool Next(std::string_view* line) {
    if (!lines_.Next(line)) return false;
    if (line->find('\0') != std::string_view::npos) {
      Fail("binary data (NUL byte): not a CSV or Simple Text Format recording");
    }
    return true;
  }

  // Blank lines are accepted only at the end; inside the data they would shift every later
  // sample in time without anyone noticing.
  void NoteBlank() { lines_.NoteBlank(); }
  void CheckNoBlankBefore() const {
    if (lines_.first_blank() != 0) FailAt(lines_.first_blank(), "blank line inside the data");
  }

  std::size_t line() const { return lines_.number(); }
  const std::string& source() const { return source_; }

 private:
  LineReader lines_;
  std::string source_;
};

void CheckTimeColumn(const Parser& parser, Recording& recording,
                     const std::vector<std::size_t>& sample_lines) {
  const auto& t = recording.times_s;
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (!(t[i] > t[i - 1])) {
      parser.FailAt(sample_lines[i], "time " + Number(t[i]) + " s does not increase (previous " +
                                         Number(t[i - 1]) + " s)");
    }
  }
  if (t.size() < 2) return;
  // Against the median step, so one gap (missing rows) is reported where it is, not as a
  // deviation of every other step from a mean it inflated.
  std::vector<double> steps(t.size() - 1);
  for (std::size_t i = 1; i < t.size(); ++i) steps[i - 1] = t[i] - t[i - 1];
  const auto mid = static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), steps.begin() + mid, steps.end());
  const double median_step = steps[static_cast<std::size_t>(mid)];
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double step = t[i] - t[i - 1];
    if (std::fabs(step - median_step) > kMaxTimeStepDeviation * median_step) {
      parser.FailAt(sample_lines[i],
                    "time step " + Number(step) + " s differs from the median step " +
                        Number(median_step) + " s by more than " +
                        Number(kMaxTimeStepDeviation * 100.0) +
                        " %: the samples are not uniformly spaced (missing rows?)");
    }
  }
  // Every step is close to the median; the mean over all of them is the better estimate when
  // the times are rounded.
  const double mean_step = (t.back() - t.front()) / static_cast<double>(t.size() - 1);
  recording.sample_rate_hz = 1.0 / mean_step;
  recording.rate_origin = "the time column";
}

Recording ParseCsv(Parser& parser) {
  Recording recording;
  recording.format = RecordingFormat::kCsv;
  std::vector<std::size_t> sample_lines;
  std::size_t columns = 0;  // 0: not known yet
  bool first_line = true;
  std::string_view line;
  while (parser.Next(&line)) {
    if (Trim(line).empty()) {
      parser.NoteBlank();
      continue;
    }
    parser.CheckNoBlankBefore();
    const std::vector<std::string_view> fields = Split(line, ',');
    std::vector<double> values(fields.size());
    std::vector<NumberKind> kinds(fields.size());
    bool all_text = true;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      kinds[i] = ParseNumber(fields[i], &values[i]);
      if (kinds[i] != NumberKind::kText) all_text = false;
    }
    const bool is_header = first_line && all_text;
    first_line = false;
    if (columns == 0) {
      if (fields.size() != 1 && fields.size() != 2) {
        parser.Fail(std::to_string(fields.size()) +
                    " comma-separated fields; expected 1 (value) or 2 (time,value)");
      }
      columns = fields.size();
    } else if (fields.size() != columns) {
      parser.Fail(std::to_string(fields.size()) + " fields, expected " + std::to_string(columns) +
                  (columns == 1 ? " (value)" : " (time,value)"));
    }
    if (is_header) continue;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      const std::string which =
          columns == 1 ? "value" : (i == 0 ? "field 1 (time)" : "field 2 (value)");
      if (kinds[i] == NumberKind::kText) {
        parser.Fail(which + " " + Quote(Trim(fields[i])) + " is not a number");
      }
      if (kinds[i] == NumberKind::kNonFinite) {
        parser.Fail(which + " " + Quote(Trim(fields[i])) + " is not a finite number");
      }
    }
    if (columns == 2) recording.times_s.push_back(values[0]);
    recording.samples.push_back(values[columns - 1]);
    sample_lines.push_back(parser.line());
  }
  if (recording.samples.empty()) parser.FailWhole("no samples (empty file or only a header)");
  if (columns == 2) CheckTimeColumn(parser, recording, sample_lines);
  return recording;
}

Recording ParseSimpleText(Parser& parser) {
  Recording recording;
  recording.format = RecordingFormat::kSimpleText;
  std::string_view line;
  if (!parser.Next(&line) || Trim(line) != kStfMagic) {
    parser.Fail("expected the Simple Text Format header '" + std::string(kStfMagic) + "'");
  }
  bool in_header = true;
  while (parser.Next(&line)) {
    const std::string_view trimmed = Trim(line);
    if (trimmed.empty()) {
      parser.NoteBlank();
      continue;
    }
    if (trimmed.front() == '#') {
      if (!in_header) parser.Fail("'#' line after the first sample");
      parser.CheckNoBlankBefore();
      // "# Key:= value"
      const std::size_t sep = trimmed.find(":=");
      if (sep == std::string_view::npos) continue;  // a free comment in the header
      const std::string_view key = Trim(trimmed.substr(1, sep - 1));
      const std::string_view value = Trim(trimmed.substr(sep + 2));
      if (key == kStfRateKey) {
        double rate = 0.0;
        if (ParseNumber(value, &rate) != NumberKind::kNumber || rate <= 0.0) {
          parser.Fail("sampling rate " + Quote(value) + " is not a positive number");
        }
        recording.sample_rate_hz = rate;
        recording.rate_origin = "line " + std::to_string(parser.line());
      } else if (key == "Labels" && SplitWhitespace(value).size() > 1) {
        parser.Fail(std::to_string(SplitWhitespace(value).size()) + " channels (" + Quote(value) +
                    "); only single-channel recordings are supported");
      }
      continue;
    }
    in_header = false;
    parser.CheckNoBlankBefore();
    const std::vector<std::string_view> fields = SplitWhitespace(trimmed);
    if (fields.size() != 1) {
      parser.Fail(std::to_string(fields.size()) +
                  " values on the line; expected one (single-channel recording)");
    }
    double value = 0.0;
    switch (ParseNumber(fields[0], &value)) {
      case NumberKind::kNumber:
        break;
      case NumberKind::kNonFinite:
        parser.Fail("value " + Quote(fields[0]) + " is not a finite number");
      case NumberKind::kText:
        parser.Fail("value " + Quote(fields[0]) + " is not a number");
    }
    recording.samples.push_back(value);
  }
  if (recording.samples.empty()) parser.FailWhole("no samples after the header");
  return recording;
}

}  // namespace

const char* ToString(RecordingFormat format) {
  switch (format) {
    case RecordingFormat::kAuto:
      return "auto";
    case RecordingFormat::kCsv:
      return "csv";
    case RecordingFormat::kSimpleText:
      return "stf";
  }
  return "?";
}

std::optional<RecordingFormat> ParseRecordingFormat(const std::string& text) {
  if (text == "auto") return RecordingFormat::kAuto;
  if (text == "csv") return RecordingFormat::kCsv;
  if (text == "stf") return RecordingFormat::kSimpleText;
  return std::nullopt;
}

Recording ParseRecording(std::string_view text, const std::string& source, RecordingFormat format) {
  if (format == RecordingFormat::kAuto) {
    LineReader probe(text);
    std::string_view first;
    if (!probe.Next(&first)) throw RecordingError(source + ": empty file, no samples");
    const std::string_view trimmed = Trim(first);
    if (trimmed == kStfMagic) {
      format = RecordingFormat::kSimpleText;
    } else if (!trimmed.empty() && trimmed.front() == '#') {
      throw RecordingError(source + ":1: unknown format: a '#' header that is not '" +
                           std::string(kStfMagic) + "'");
    } else {
      format = RecordingFormat::kCsv;
    }
  }
  Parser parser(text, source);
  return format == RecordingFormat::kSimpleText ? ParseSimpleText(parser) : ParseCsv(parser);
}

Recording ReadRecording(const std::string& path, RecordingFormat format) {
  std::string text, error;
  if (!textio::ReadWholeFile(path, &text, &error)) throw RecordingError(path + ": " + error);
  return ParseRecording(text, path, format);
}

}  // namespace tentacle::emg
