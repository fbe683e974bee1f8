// Strict CSV and Simple Text Format parsers.
#include "tentacle/emg/recording_reader.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <sstream>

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

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

std::string Quote(std::string_view s) {
  std::string out = "'";
  for (char c : s.substr(0, kMaxQuoted)) {
    out += (static_cast<unsigned char>(c) < 0x20) ? '?' : c;
  }
  if (s.size() > kMaxQuoted) out += "...";
  return out + "'";
}

enum class FieldKind { kNumber, kNonFinite, kText };

FieldKind ParseField(std::string_view field, double* value) {
  field = Trim(field);
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);  // from_chars rejects '+'
  if (field.empty()) return FieldKind::kText;
  const char* end = field.data() + field.size();
  auto [ptr, ec] = std::from_chars(field.data(), end, *value, std::chars_format::general);
  if (ec != std::errc() || ptr != end) return FieldKind::kText;
  return std::isfinite(*value) ? FieldKind::kNumber : FieldKind::kNonFinite;
}

// Splits text into lines (without '\n'), numbering from 1; a final '\n' does not start a line.
class Lines {
 public:
  explicit Lines(std::string_view text) : rest_(text) {
    // A UTF-8 byte order mark is not part of the first line.
    if (rest_.substr(0, 3) == "\xEF\xBB\xBF") rest_.remove_prefix(3);
  }
  bool Next(std::string_view* line) {
    if (rest_.empty()) return false;
    const std::size_t eol = rest_.find('\n');
    *line = rest_.substr(0, eol);
    rest_ = eol == std::string_view::npos ? std::string_view() : rest_.substr(eol + 1);
    ++number_;
    if (!line->empty() && line->back() == '\r') line->remove_suffix(1);
    return true;
  }
  std::size_t number() const { return number_; }

 private:
  std::string_view rest_;
  std::size_t number_ = 0;
};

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
  void NoteBlank() {
    if (first_blank_ == 0) first_blank_ = lines_.number();
  }
  void CheckNoBlankBefore() const {
    if (first_blank_ != 0) FailAt(first_blank_, "blank line inside the data");
  }

  std::size_t line() const { return lines_.number(); }
  const std::string& source() const { return source_; }

 private:
  Lines lines_;
  std::string source_;
  std::size_t first_blank_ = 0;
};

std::vector<std::string_view> Split(std::string_view line, char separator) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(separator, start);
    fields.push_back(line.substr(start, comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return fields;
}

std::vector<std::string_view> SplitWhitespace(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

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
    std::vector<FieldKind> kinds(fields.size());
    bool all_text = true;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      kinds[i] = ParseField(fields[i], &values[i]);
      if (kinds[i] != FieldKind::kText) all_text = false;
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
      if (kinds[i] == FieldKind::kText) {
        parser.Fail(which + " " + Quote(Trim(fields[i])) + " is not a number");
      }
      if (kinds[i] == FieldKind::kNonFinite) {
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
        if (ParseField(value, &rate) != FieldKind::kNumber || rate <= 0.0) {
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
    switch (ParseField(fields[0], &value)) {
      case FieldKind::kNumber:
        break;
      case FieldKind::kNonFinite:
        parser.Fail("value " + Quote(fields[0]) + " is not a finite number");
      case FieldKind::kText:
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
    Lines probe(text);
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
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, Closer> file(std::fopen(path.c_str(), "rb"));
  if (!file) throw RecordingError(path + ": cannot open: " + std::strerror(errno));
  std::string text;
  char buffer[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, file.get())) > 0) text.append(buffer, n);
  if (std::ferror(file.get()) != 0) {
    throw RecordingError(path + ": cannot read: " + std::strerror(errno));
  }
  return ParseRecording(text, path, format);
}

}  // namespace tentacle::emg
