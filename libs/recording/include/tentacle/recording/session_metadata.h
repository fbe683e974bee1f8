// The metadata a recording starts with, from the recorder's command line: what ran (scenario,
// user profile, software version, host, start time, what is recorded and how) as the "session"
// record, each config file in use with its text as a "config/<NAME>" record, and the caller's
// own key=value pairs in "session" too. Bad input (a pair without '=', a config that cannot be
// read) is an error naming it.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "tentacle/recording/recorder.h"

namespace tentacle::recording {

struct SessionInputs {
  std::string scenario_path;  ///< "" when none; else recorded with its text
  std::string user;           ///< the user profile name
  std::string software_version;
  std::string host;
  std::int64_t start_time_ns = 0;         ///< CLOCK_REALTIME
  std::vector<std::string> topics;        ///< what is recorded
  std::string compression;                ///< "zstd" or "none"
  std::vector<std::string> extra;         ///< "key=value", added to "session"
  std::vector<std::string> config_files;  ///< "NAME=PATH", one "config/NAME" record each
};

/// The records of `inputs`; throws std::invalid_argument naming the item that is wrong.
std::vector<MetadataRecord> SessionMetadata(const SessionInputs& inputs);

/// "a=1,b=2" -> {"a=1", "b=2"}, items trimmed, empty ones dropped.
std::vector<std::string> SplitList(std::string_view list);

/// The file name of `path` without its folder and its extension ("deploy/x/grasp.txtpb" ->
/// "grasp").
std::string Stem(std::string_view path);

/// 2026-12-17T23:58:59.123Z from CLOCK_REALTIME ns.
std::string UtcIso8601(std::int64_t time_ns);
/// 20261217T235859Z (for file names, as tentacle-launch's ${UTC_TIME}).
std::string UtcCompact(std::int64_t time_ns);

}  // namespace tentacle::recording
