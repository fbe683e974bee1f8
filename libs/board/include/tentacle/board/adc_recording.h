// Recordings the simulator replays as if the board sampled them: BioSPPy's "Simple Text Format"
// (a "# Simple Text Format" line, "# Key:= value" header lines, then one integer ADC count per
// line) or a single-column CSV of integer counts with an optional header row. Strict: every
// problem is a RecordingError naming the source and the line; nothing is skipped silently.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace tentacle::board {

class RecordingError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct AdcRecording {
  std::vector<std::uint16_t> counts;  ///< one channel, in file order
  double sample_rate_hz = 0.0;        ///< from "# Sampling Rate (Hz):="; 0 when not stated
  int adc_bits = 0;                   ///< from "# Resolution:="; 0 when not stated
  bool simple_text_format = false;
};

/// Parses `text`; `source` names it in errors ("source:line: problem"). Counts must be integers
/// in 0..65535, and below 2^Resolution when the header gives one.
AdcRecording ParseAdcRecording(std::string_view text, const std::string& source);

/// Reads and parses the file at `path`; a missing or unreadable file is a RecordingError.
AdcRecording ReadAdcRecording(const std::string& path);

}  // namespace tentacle::board
