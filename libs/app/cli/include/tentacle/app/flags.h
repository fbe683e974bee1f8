// A small, strict command-line parser shared by every Tentacle executable: `--name value` or
// `--name=value`; unknown flags, missing values and malformed numbers are errors that name the
// flag. No middleware: the offline tools and the simulators use it as the services do.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace tentacle::app {

class Flags {
 public:
  void AddString(const std::string& name, const std::string& help, std::string* target);
  void AddInt(const std::string& name, const std::string& help, int* target);
  void AddDouble(const std::string& name, const std::string& help, double* target);
  void AddBool(const std::string& name, const std::string& help, bool* target);  ///< a switch
  /// Remaining non-flag arguments are collected here (otherwise they are an error).
  void AllowPositional(const std::string& name, const std::string& help,
                       std::vector<std::string>* target);

  /// Parses argv[1..]; returns an empty string on success, otherwise the error.
  std::string Parse(int argc, const char* const* argv);
  std::string Usage(const std::string& program, const std::string& summary) const;

 private:
  struct Flag {
    std::string name, help, kind;
    std::function<std::string(const std::string&)> set;  // returns error or ""
    std::string default_text;
  };
  std::vector<Flag> flags_;
  std::string positional_name_, positional_help_;
  std::vector<std::string>* positional_ = nullptr;
};

}  // namespace tentacle::app
