// Reading what the rig writes for the tests: a JSON file (the session's summary), and the tail of
// a child's output for a failure message.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tentacle::testing {

/// The JSON document in `path`, or nullopt when the file is missing or not JSON.
std::optional<nlohmann::json> ReadJsonFile(const std::string& path);

/// The last `chars` characters of `lines`, one line per row.
std::string Tail(const std::vector<std::string>& lines, std::size_t chars);

}  // namespace tentacle::testing
