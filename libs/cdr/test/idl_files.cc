// Reads idl/*.idl from TENTACLE_SOURCE_DIR (compiled in by the test helper).
#include "idl_files.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace tentacle::cdr::testing {

const std::vector<std::string>& TopicIdlFiles() {
  static const std::vector<std::string> kFiles = {"emg",      "control", "actuation",   "detection",
                                                  "tentacle", "haptics", "calibration", "health"};
  return kFiles;
}

std::string ReadIdl(const std::string& name) {
  const std::string path = std::string(TENTACLE_SOURCE_DIR) + "/idl/" + name + ".idl";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string ResolvedIdl(const std::string& name) {
  std::string text = ReadIdl(name);
  const std::string include = "#include \"header.idl\"";
  const std::size_t at = text.find(include);
  if (at == std::string::npos) throw std::runtime_error(name + ".idl does not include header.idl");
  text.replace(at, include.size(), ReadIdl("header"));
  return text;
}

}  // namespace tentacle::cdr::testing
