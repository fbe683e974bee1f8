// Reading EMG recordings for the offline tools: CSV (one column of samples, or time,value;
// an optional header row) and BioSPPy's "Simple Text Format" ('#' header lines with
// "# Sampling Rate (Hz):= 1000.00", then one number per line). Parsing is strict: every
// problem is a RecordingError naming the source and the line, never a silently skipped row.
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace tentacle::emg {

enum class RecordingFormat {
  kAuto,  ///< Simple Text Format when line 1 is "# Simple Text Format", otherwise CSV
  kCsv,
  kSimpleText,
};

/// "auto", "csv", "stf".
const char* ToString(RecordingFormat format);
std::optional<RecordingFormat> ParseRecordingFormat(const std::string& text);

/// A single-channel recording.
struct Recording {
  RecordingFormat format = RecordingFormat::kCsv;  ///< the format actually parsed
  std::vector<double> samples;                     ///< every sample, finite, in file order
  std::vector<double> times_s;  ///< the time column (s), when the CSV had one; else empty
  /// The rate the file states (Simple Text Format header, or 1 / mean step of the time column),
  /// Hz; 0 when the file does not say.
  double sample_rate_hz = 0.0;
  /// Where that rate comes from, for messages ("line 2", "the time column"); empty when none.
  std::string rate_origin;
};

/// A malformed or unreadable recording; what() is "source:line: problem" (or "source: problem").
class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Largest relative deviation of one time step from the median step accepted in a time column.
inline constexpr double kMaxTimeStepDeviation = 0.1;

/// Parses `text`; `source` names it in errors. Throws RecordingError.
Recording ParseRecording(std::string_view text, const std::string& source,
                         RecordingFormat format = RecordingFormat::kAuto);

/// Reads and parses the file at `path`. Throws RecordingError (also for a missing file).
Recording ReadRecording(const std::string& path, RecordingFormat format = RecordingFormat::kAuto);

}  // namespace tentacle::emg
