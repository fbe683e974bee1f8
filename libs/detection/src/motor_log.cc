// CSV reading for motor logs, strict so a lab learns which line of its log is wrong instead of
// getting a silently shortened or reinterpreted signal.
#include "tentacle/detection/motor_log.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "tentacle/textio/lines.h"

namespace tentacle::detection {

namespace {

// A field without its blanks and without the double quotes a spreadsheet may put around it.
std::string Trim(std::string_view text) {
  text = textio::Trim(text);
  if (text.size() >= 2 && text.front() == '"' && text.back() == '"') {
    text = text.substr(1, text.size() - 2);
  }
  return std::string(text);
}

std::vector<std::string> SplitFields(std::string_view line) {
  std::vector<std::string> fields;
  for (const std::string_view field : textio::Split(line, ',')) fields.push_back(Trim(field));
  return fields;
}

bool IsSkippable(std::string_view line) {
  const std::string trimmed = Trim(line);
  return trimmed.empty() || trimmed.front() == '#';
}

// Why the header is not comma-separated CSV, or nothing when it may be.
std::optional<std::string> UnknownFormat(std::string_view header) {
  for (const char c : header) {
    const auto u = static_cast<unsigned char>(c);
    if (u == 0 || (u < 0x20 && c != '\t')) {
      return std::string("unknown format: binary data where a CSV header was expected");
    }
  }
  const std::string trimmed = Trim(header);
  if (trimmed.front() == '{' || trimmed.front() == '[') {
    return std::string("unknown format: this looks like JSON; expected a CSV header");
  }
  if (header.find(',') == std::string::npos) {
    if (header.find(';') != std::string::npos) {
      return std::string("unknown format: the header is ';'-separated; expected commas");
    }
    if (header.find('\t') != std::string::npos) {
      return std::string("unknown format: the header is tab-separated; expected commas");
    }
  }
  return std::nullopt;
}

// Parses a whole field as a finite number; otherwise the reason.
std::optional<std::string> ParseNumber(const std::string& field, const std::string& column,
                                       double* value) {
  if (field.empty()) return column + " is empty";
  switch (textio::ParseNumber(field, value)) {
    case textio::NumberKind::kNumber:
      return std::nullopt;
    case textio::NumberKind::kNonFinite:
      if (std::isnan(*value)) return column + " is NaN";
      return column + " '" + field + "' is not finite";
    case textio::NumberKind::kText:
      break;
  }
  return column + " '" + field + "' is not a number";
}

}  // namespace

MotorLogError::MotorLogError(const std::string& source, int line, const std::string& what)
    : std::runtime_error(source + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                         what),
      line_(line) {}

MotorLog ParseMotorLogCsv(std::istream& in, const std::string& source) {
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  textio::LineReader lines(text);
  std::string_view line;
  bool have_header = false;
  while (!have_header && lines.Next(&line)) {
    if (!IsSkippable(line)) have_header = true;
  }
  int line_number = static_cast<int>(lines.number());
  if (!have_header) {
    throw MotorLogError(source, std::max(line_number, 1),
                        "no CSV header (expected one naming t_s and current_ma)");
  }
  if (auto why = UnknownFormat(line)) throw MotorLogError(source, line_number, *why);

  const std::vector<std::string> names = SplitFields(line);
  int t_column = -1;
  int current_column = -1;
  int velocity_column = -1;
  int present_column = -1;
  for (std::size_t i = 0; i < names.size(); ++i) {
    int* target = nullptr;
    if (names[i] == "t_s") target = &t_column;
    if (names[i] == "current_ma") target = &current_column;
    if (names[i] == "velocity") target = &velocity_column;
    if (names[i] == "present_velocity") target = &present_column;
    if (target == nullptr) continue;
    if (*target >= 0) {
      throw MotorLogError(source, line_number, "column '" + names[i] + "' appears twice");
    }
    *target = static_cast<int>(i);
  }
  for (const auto& [column, name] : {std::pair{t_column, "t_s"}, {current_column, "current_ma"}}) {
    if (column < 0) {
      throw MotorLogError(
          source, line_number,
          std::string("the header has no '") + name + "' column (header: '" + Trim(line) + "')");
    }
  }

  MotorLog log;
  log.has_velocity = velocity_column >= 0;
  log.has_present_velocity = present_column >= 0;
  while (lines.Next(&line)) {
    line_number = static_cast<int>(lines.number());
    if (IsSkippable(line)) continue;
    const std::vector<std::string> fields = SplitFields(line);
    if (fields.size() != names.size()) {
      throw MotorLogError(source, line_number,
                          std::to_string(fields.size()) + " fields, but the header has " +
                              std::to_string(names.size()));
    }
    MotorLogRow row;
    row.line = line_number;
    auto read = [&](int column, const char* name, double* value) {
      if (auto why = ParseNumber(fields[static_cast<std::size_t>(column)], name, value)) {
        throw MotorLogError(source, line_number, *why);
      }
    };
    read(t_column, "t_s", &row.t_s);
    read(current_column, "current_ma", &row.current_ma);
    if (log.has_velocity) read(velocity_column, "velocity", &row.velocity_rad_s);
    row.present_velocity_rad_s = row.velocity_rad_s;
    if (log.has_present_velocity) {
      read(present_column, "present_velocity", &row.present_velocity_rad_s);
    }
    if (!log.rows.empty() && !(row.t_s > log.rows.back().t_s)) {
      throw MotorLogError(source, line_number,
                          "t_s " + fields[static_cast<std::size_t>(t_column)] +
                              " does not increase (line " + std::to_string(log.rows.back().line) +
                              " has " + std::to_string(log.rows.back().t_s) + ")");
    }
    log.rows.push_back(row);
  }
  if (log.rows.empty()) {
    throw MotorLogError(source, line_number, "no data rows after the header");
  }
  return log;
}

MotorLog ReadMotorLogCsv(const std::string& path) {
  if (path == "-") return ParseMotorLogCsv(std::cin, "<stdin>");
  std::ifstream in(path);
  if (!in) throw MotorLogError(path, 0, "cannot be opened (missing file or no permission)");
  return ParseMotorLogCsv(in, path);
}

SampleTiming EstimateTiming(const MotorLog& log, const std::string& source) {
  if (log.rows.size() < 2) {
    throw MotorLogError(source, log.rows.empty() ? 0 : log.rows.front().line,
                        "one row is not enough to derive the sample rate (give --rate)");
  }
  std::vector<double> dt_s;
  dt_s.reserve(log.rows.size() - 1);
  for (std::size_t i = 1; i < log.rows.size(); ++i) {
    dt_s.push_back(log.rows[i].t_s - log.rows[i - 1].t_s);
  }
  SampleTiming timing;
  timing.max_dt_s = *std::max_element(dt_s.begin(), dt_s.end());
  std::vector<double> sorted = dt_s;
  const auto middle = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
  std::nth_element(sorted.begin(), middle, sorted.end());
  timing.median_dt_s = *middle;
  timing.rate_hz = 1.0 / timing.median_dt_s;
  for (const double dt : dt_s) {
    if (std::fabs(dt - timing.median_dt_s) > 0.5 * timing.median_dt_s) ++timing.irregular_intervals;
  }
  return timing;
}

std::vector<Detection> DetectInLog(const MotorLog& log, const ContactDetectorConfig& config,
                                   LogRunSummary* summary) {
  ContactDetector detector(config);
  std::int64_t armed = 0;
  // Without velocity, any constant above the motion threshold makes the log one motion.
  const double always_moving_rad_s = 2.0 * config.motion_threshold_rad_s + 1.0;
  std::vector<Detection> detections;
  for (const MotorLogRow& row : log.rows) {
    const double velocity = log.has_velocity ? row.velocity_rad_s : always_moving_rad_s;
    const double present = log.has_velocity || log.has_present_velocity ? row.present_velocity_rad_s
                                                                        : always_moving_rad_s;
    const Phase before = detector.phase();
    if (auto detection = detector.Update(row.t_s, row.current_ma, velocity, present)) {
      detections.push_back(*detection);
    }
    if (before != Phase::kArmed && detector.phase() == Phase::kArmed) ++armed;
  }
  if (summary != nullptr) {
    summary->motions = detector.motions();
    summary->armed_motions = armed;
    summary->invalid_samples = detector.invalid_samples();
    summary->gaps = detector.gaps();
  }
  return detections;
}

}  // namespace tentacle::detection
