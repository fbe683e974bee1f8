// Export of an MCAP recording for analysis (what `tentacle-export FILE --csv DIR` does): one CSV
// per channel, every member of its type flattened into columns (libs/cdr), decoded with the
// schema stored in the file, never with our generated types, so a recording of any version of
// our IDL reads as it was written. Each row starts with the message's MCAP log_time and
// publish_time, in ns and in s; every `*_time_ns` member is followed by the same time in s
// (`header.source_time_ns`, `header.source_time_s`), an exact decimal (the integer ns with the
// point moved, no floating-point rounding). Enums are written as their names (numbers with
// `enum_numbers`), booleans as 0/1, floats as the shortest text that reads back to the same value.
//
// Everything is read and decoded before the first file is written, so a bad recording leaves no
// CSV behind; each CSV is written beside its place and renamed into it when complete.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace tentacle::exporter {

/// A recording that cannot be exported: names the file and, where one applies, the channel, the
/// topic, the message and the byte offset (from the MCAP reader or the CDR decoder).
class ExportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ExportOptions {
  /// Topics to export; empty: every channel of the file. A topic the file lacks is an error.
  std::vector<std::string> topics;
  bool enum_numbers = false;  ///< enums as their numbers instead of their names
};

struct TopicExport {
  std::string topic, type, path;
  std::uint16_t channel_id = 0;
  std::uint64_t rows = 0;
  std::size_t columns = 0;
};

/// Exports every channel (or options.topics) of the MCAP file `mcap_path` into directory `dir`
/// (created when missing), one `CsvFileName(topic)` each. Channels must have message encoding
/// `cdr` and a schema of encoding `omgidl` naming a struct of its IDL text. Throws ExportError.
std::vector<TopicExport> ExportCsv(const std::string& mcap_path, const std::string& dir,
                                   const ExportOptions& options = {});

/// "tentacle/emg/raw" -> "tentacle_emg_raw.csv" (every character but [A-Za-z0-9_-.] becomes '_').
std::string CsvFileName(std::string_view topic);

/// `ns` as seconds, exactly: 1765999999123456789 -> "1765999999.123456789", -5 -> "-0.000000005".
std::string NsToSeconds(std::int64_t ns);
std::string NsToSeconds(std::uint64_t ns);

/// `cell` as a CSV field (RFC 4180): quoted when it holds a comma, a quote, a line break or
/// leading or trailing space, quotes doubled.
void AppendCsvField(std::string_view cell, std::string& out);

}  // namespace tentacle::exporter
