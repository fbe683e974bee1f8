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

/// An error about the config file `path` as the log says it: "path: what", unless `what` already
/// names the file first (the loader's own errors do); `what` alone when there is no file.
std::string InFile(const std::string& path, const std::string& what);

/// Throws ConfigError "field: V is outside (low, high]" unless low < value <= high: the check of
/// a period, timeout or rate, where zero or less would make a loop spin.
void RequireInRange(double value, const std::string& field, double low, double high);

/// Throws ConfigError "<settings' type name>: problem" unless `problem` is empty.
void ThrowIfInvalid(const std::string& problem, const google::protobuf::Message& settings);

/// `config` (a plain config struct with `std::string Validate() const`, built from `settings`)
/// when it validates; otherwise the ConfigError of ThrowIfInvalid.
template <typename Config>
Config Validated(Config config, const google::protobuf::Message& settings) {
  ThrowIfInvalid(config.Validate(), settings);
  return config;
}

/// Loads `path` as a `Settings` message and returns `convert(settings)`, every ConfigError of
/// either step naming the file first: the one shape of every Load...Config(path).
template <typename Settings, typename Convert>
auto LoadConverted(const std::string& path, Convert&& convert) {
  Settings settings;
  LoadTextFile(path, settings);
  try {
    return convert(settings);
  } catch (const ConfigError& error) {
    throw ConfigError(path + ": " + error.what());
  }
}

}  // namespace tentacle::config
