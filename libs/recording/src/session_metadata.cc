// The recording's opening metadata (session_metadata.h).
#include "tentacle/recording/session_metadata.h"

#include <cstdio>
#include <ctime>
#include <stdexcept>

#include "tentacle/textio/lines.h"

namespace tentacle::recording {
namespace {

std::pair<std::string, std::string> KeyValue(const std::string& item, std::string_view what) {
  const auto eq = item.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw std::invalid_argument(std::string(what) + ": '" + item + "' is not " +
                                (what == "--config-files" ? "NAME=PATH" : "key=value"));
  }
  return {item.substr(0, eq), item.substr(eq + 1)};
}

std::string FileText(const std::string& path, std::string_view what) {
  std::string text, error;
  if (!textio::ReadWholeFile(path, &text, &error)) {
    throw std::invalid_argument(std::string(what) + ": " + path + ": " + error);
  }
  return text;
}

}  // namespace

std::vector<std::string> SplitList(std::string_view list) {
  std::vector<std::string> items;
  for (std::string_view item : textio::Split(list, ',')) {
    item = textio::Trim(item);
    if (!item.empty()) items.emplace_back(item);
  }
  return items;
}

std::string Stem(std::string_view path) {
  const auto slash = path.rfind('/');
  if (slash != std::string_view::npos) path.remove_prefix(slash + 1);
  const auto dot = path.rfind('.');
  if (dot != std::string_view::npos && dot > 0) path = path.substr(0, dot);
  return std::string(path);
}

std::string UtcIso8601(std::int64_t time_ns) {
  const std::time_t seconds = static_cast<std::time_t>(time_ns / 1'000'000'000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[64];
  const auto ms = static_cast<int>((time_ns / 1'000'000) % 1000);
  std::snprintf(text, sizeof(text), "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", utc.tm_year + 1900,
                utc.tm_mon + 1, utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec, ms);
  return text;
}

std::string UtcCompact(std::int64_t time_ns) {
  const std::time_t seconds = static_cast<std::time_t>(time_ns / 1'000'000'000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[32];
  std::strftime(text, sizeof(text), "%Y%m%dT%H%M%SZ", &utc);
  return text;
}

std::vector<MetadataRecord> SessionMetadata(const SessionInputs& inputs) {
  MetadataRecord session{"session", {}};
  auto& s = session.second;
  s["user"] = inputs.user;
  s["software_version"] = inputs.software_version;
  s["host"] = inputs.host;
  s["start_time_ns"] = std::to_string(inputs.start_time_ns);
  s["start_time_utc"] = UtcIso8601(inputs.start_time_ns);
  s["compression"] = inputs.compression;
  std::string topics;
  for (const auto& topic : inputs.topics) topics += (topics.empty() ? "" : ",") + topic;
  s["topics"] = topics;
  std::vector<MetadataRecord> records;
  if (!inputs.scenario_path.empty()) {
    s["scenario"] = Stem(inputs.scenario_path);
    s["scenario_path"] = inputs.scenario_path;
    records.push_back(
        {"config/scenario",
         {{"path", inputs.scenario_path}, {"text", FileText(inputs.scenario_path, "--scenario")}}});
  }
  for (const auto& item : inputs.extra) {
    auto [key, value] = KeyValue(item, "--metadata");
    s[key] = value;
  }
  for (const auto& item : inputs.config_files) {
    auto [name, path] = KeyValue(item, "--config-files");
    if (path.empty()) throw std::invalid_argument("--config-files: '" + item + "' has no path");
    records.push_back(
        {"config/" + name, {{"path", path}, {"text", FileText(path, "--config-files")}}});
  }
  records.insert(records.begin(), std::move(session));
  return records;
}

}  // namespace tentacle::recording
