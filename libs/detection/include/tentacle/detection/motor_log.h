// Offline side of the contact detector: reading a lab's motor log from CSV and running the
// detector over it (what `tentacle-detect` does). The CSV header names the columns, in any order:
// `t_s` (s) and `current_ma` (mA) are required, `velocity` (rad/s) is optional, other columns are
// ignored. Every problem is a MotorLogError whose message names the source and the line.
#pragma once

#include <cstdint>
#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

#include "tentacle/detection/contact_detector.h"

namespace tentacle::detection {

/// A bad log: the message reads "<source>:<line>: <what>", or "<source>: <what>" when no line
/// applies (line() is then 0).
class MotorLogError : public std::runtime_error {
 public:
  MotorLogError(const std::string& source, int line, const std::string& what);
  int line() const { return line_; }

 private:
  int line_;
};

struct MotorLogRow {
  double t_s = 0.0;
  double current_ma = 0.0;
  double velocity_rad_s = 0.0;  ///< 0 when the log has no velocity column
  /// The servo's present velocity (column present_velocity), for motion compensation; the
  /// velocity when the log has none.
  double present_velocity_rad_s = 0.0;
  int line = 0;  ///< 1-based line in the source, for messages
};

struct MotorLog {
  std::vector<MotorLogRow> rows;
  bool has_velocity = false;
  bool has_present_velocity = false;
};

/// Parses CSV from `in`; `source` names it in errors. Blank lines and lines starting with '#' are
/// skipped; fields may be surrounded by spaces or double quotes; CRLF is accepted. Errors: a header
/// that is not comma-separated CSV (binary, JSON, ';' or tab separated), a missing or repeated
/// required column, a row with a different field count, a field that is not a number, a NaN or
/// infinite value, a time that does not increase, and a log without data rows.
MotorLog ParseMotorLogCsv(std::istream& in, const std::string& source);

/// Opens and parses `path` ("-" reads standard input); a missing file is an error naming it.
MotorLog ReadMotorLogCsv(const std::string& path);

/// Spacing of the samples, from the median interval (robust to an occasional gap): for a report
/// on the log's regularity, or for a grid rate the user asked to derive (tentacle-detect --rate 0).
struct SampleTiming {
  double rate_hz = 0.0;  ///< 1 / median interval
  double median_dt_s = 0.0;
  double max_dt_s = 0.0;
  int irregular_intervals = 0;  ///< intervals more than 50 % off the median
};

/// Timing of a log with at least two rows (MotorLogError otherwise).
SampleTiming EstimateTiming(const MotorLog& log, const std::string& source);

/// What happened over a log besides the detections.
struct LogRunSummary {
  std::int64_t motions = 0;
  std::int64_t armed_motions = 0;  ///< motions that lasted past settling and baseline
  std::int64_t invalid_samples = 0;
  std::int64_t gaps = 0;  ///< intervals over max_gap_s (and steps back) that restarted the detector
};

/// Runs a fresh detector over the log, in order, each row at its t_s. Without a velocity column
/// the whole log is one motion in the positive direction. `summary` (optional) receives the counts.
std::vector<Detection> DetectInLog(const MotorLog& log, const ContactDetectorConfig& config,
                                   LogRunSummary* summary = nullptr);

}  // namespace tentacle::detection
