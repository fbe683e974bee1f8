// Strict parser of single-channel ADC recordings.
#include "tentacle/board/adc_recording.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace tentacle::board {

namespace {

constexpr std::string_view kStfMagic = "# Simple Text Format";

std::string_view Trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r')) {
    text.remove_suffix(1);
  }
  return text;
}

bool ParseInteger(std::string_view text, long& value) {
  if (text.empty() || text.size() > 12) return false;
  const std::string copy(text);
  char* end = nullptr;
  errno = 0;
  value = std::strtol(copy.c_str(), &end, 10);
  return errno == 0 && end == copy.c_str() + copy.size();
}

bool ParseNumber(std::string_view text, double& value) {
  if (text.empty()) return false;
  const std::string copy(text);
  char* end = nullptr;
  value = std::strtod(copy.c_str(), &end);
  return end == copy.c_str() + copy.size() && std::isfinite(value);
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
  std::size_t line_number = 0;
  std::size_t blank_line = 0;  // first blank line seen; only trailing ones are allowed
  bool first = true;
  bool in_header = false;
  while (!text.empty()) {
    const std::size_t newline = text.find('\n');
    std::string_view raw = text.substr(0, newline);
    text.remove_prefix(newline == std::string_view::npos ? text.size() : newline + 1);
    ++line_number;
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
      if (blank_line == 0) blank_line = line_number;
      continue;
    }
    if (blank_line != 0) Fail(source, blank_line, "blank line inside the data");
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
  std::ifstream file(path, std::ios::binary);
  if (!file) throw RecordingError(path + ": cannot open the recording");
  std::ostringstream content;
  content << file.rdbuf();
  if (file.bad()) throw RecordingError(path + ": read error");
  return ParseAdcRecording(content.str(), path);
}

}  // namespace tentacle::board
