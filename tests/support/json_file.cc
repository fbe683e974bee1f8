#include "json_file.h"

#include <fstream>
#include <sstream>

namespace tentacle::testing {

std::optional<nlohmann::json> ReadJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json document = nlohmann::json::parse(text.str(), nullptr, false);
  if (document.is_discarded()) return std::nullopt;
  return document;
}

std::string Tail(const std::vector<std::string>& lines, std::size_t chars) {
  std::string all;
  for (const auto& line : lines) all += line + "\n";
  return all.size() > chars ? all.substr(all.size() - chars) : all;
}

}  // namespace tentacle::testing
