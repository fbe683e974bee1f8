// Loading and saving Protobuf text-format files with errors that name the file, the line and the
// field: an unknown field, a malformed value or a wrong type is an error, never a silent default.
#pragma once

#include <stdexcept>
#include <string>

namespace google::protobuf {
class Message;
}

namespace tentacle::config {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses `text` into `message` (cleared first). `source` names the input in errors
/// ("file.txtpb:3:5: Message type \"x.Y\" has no field named \"bogus\"").
void ParseText(const std::string& text, const std::string& source,
               google::protobuf::Message& message);

/// Reads `path` and parses it; a missing or unreadable file is a ConfigError naming it.
void LoadTextFile(const std::string& path, google::protobuf::Message& message);

/// Writes `message` as text to `path` atomically (temporary file, then rename), creating the
/// parent directory if needed.
void SaveTextFile(const std::string& path, const google::protobuf::Message& message);

/// The message as text format.
std::string ToText(const google::protobuf::Message& message);

/// A value as the validation messages of every config quote it: printf's %g, the shortest form
/// ("0.3", "1e+06", "nan").
std::string FormatValue(double value);

}  // namespace tentacle::config
