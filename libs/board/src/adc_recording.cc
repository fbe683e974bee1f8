// Strict parser of single-channel ADC recordings.
#include "tentacle/board/adc_recording.h"

#include "tentacle/textio/lines.h"

namespace tentacle::board {

namespace {

constexpr std::string_view kStfMagic = "# Simple Text Format";

using textio::Trim;

bool ParseInteger(std::string_view text, long& value) {
  return text.size() <= 12 && textio::ParseInteger(text, &value);
}

bool ParseNumber(std::string_view text, double& value) {
  return textio::ParseNumber(text, &value) == textio::NumberKind::kNumber;
}

bool HasLetter(std::string_view text) {
  for (const char c : text) {
    if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z')) return true;
  }
  return false;
}

[[noreturn]] void Fail(const std::string& source, std::size_t line, const std::string& what) {
  throw RecordingError(source + ":" + std::to_string(line) + ": " + what);
}

}  // namespace

AdcRecording ParseAdcRecording(std::string_view text, const std::string& source) {
  AdcRecording recording;
  textio::LineReader lines(text);
  bool first = true;
  bool in_header = false;
  std::string_view raw;
  while (lines.Next(&raw)) {
    const std::size_t line_number = lines.number();
    const std::string_view line = Trim(raw);
    if (first) {
      first = false;
      if (line == kStfMagic) {
        recording.simple_text_format = true;
        in_header = true;
        continue;
      }
    }
    if (line.empty()) {
      lines.NoteBlank();  // only trailing blank lines are allowed
      continue;
    }
    if (lines.first_blank() != 0) Fail(source, lines.first_blank(), "blank line inside the data");
    if (line.front() == '#') {
      if (!recording.simple_text_format) {
        Fail(source, line_number,
             "'#' line in a CSV recording (a Simple Text Format file starts with '" +
                 std::string(kStfMagic) + "')");
      }
      if (!in_header) Fail(source, line_number, "header line after the data started");
      const std::size_t assign = line.find(":=");
      if (assign == std::string_view::npos) {
        Fail(source, line_number, "header line without ':=': '" + std::string(line) + "'");
      }
      const std::string_view key = Trim(line.substr(1, assign - 1));
      const std::string_view value = Trim(line.substr(assign + 2));
      if (key == "Sampling Rate (Hz)") {
        if (!ParseNumber(value, recording.sample_rate_hz) || recording.sample_rate_hz <= 0.0) {
          Fail(source, line_number, "sampling rate '" + std::string(value) + "' is not > 0");
        }
      } else if (key == "Resolution") {
        long bits = 0;
        if (!ParseInteger(value, bits) || bits < 1 || bits > 16) {
          Fail(source, line_number, "resolution '" + std::string(value) + "' is not 1..16 bits");
        }
        recording.adc_bits = static_cast<int>(bits);
      } else if (key == "Labels") {
        if (value.find_first_of(" \t,") != std::string_view::npos) {
          Fail(source, line_number,
               "more than one channel ('" + std::string(value) +
                   "'); only single-channel recordings are replayed");
        }
      }
      // Other keys ("Units", "Date", ...) describe the recording; nothing to check.
      continue;
    }
    in_header = false;
    long value = 0;
    if (!ParseInteger(line, value)) {
      // A CSV may open with a header row of column names (not "1e3": that is a number).
      double number = 0.0;
      if (!recording.simple_text_format && line_number == 1 && HasLetter(line) &&
          !ParseNumber(line, number)) {
        if (line.find(',') != std::string_view::npos) {
          Fail(source, line_number, "more than one column; only single-channel recordings");
        }
        continue;
      }
      Fail(source, line_number,
           "'" + std::string(line) + "' is not an integer ADC count (one column only)");
    }
    if (value < 0 || value > 65535) {
      Fail(source, line_number, "count " + std::to_string(value) + " is outside 0..65535");
    }
    if (recording.adc_bits > 0 && value >= (1L << recording.adc_bits)) {
      Fail(source, line_number,
           "count " + std::to_string(value) + " does not fit the stated " +
               std::to_string(recording.adc_bits) + "-bit resolution");
    }
    recording.counts.push_back(static_cast<std::uint16_t>(value));
  }
  if (recording.counts.empty()) throw RecordingError(source + ": no samples");
  return recording;
}

AdcRecording ReadAdcRecording(const std::string& path) {
  std::string content, error;
  if (!textio::ReadWholeFile(path, &content, &error)) throw RecordingError(path + ": " + error);
  return ParseAdcRecording(content, path);
}

}  // namespace tentacle::board
