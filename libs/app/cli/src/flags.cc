// The strict parser behind every executable's command line.
#include "tentacle/app/flags.h"

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>

namespace tentacle::app {

void Flags::AddString(const std::string& name, const std::string& help, std::string* target) {
  flags_.push_back({name, help, "TEXT",
                    [target](const std::string& v) {
                      *target = v;
                      return std::string();
                    },
                    *target});
}

void Flags::AddInt(const std::string& name, const std::string& help, int* target) {
  flags_.push_back({name, help, "N",
                    [target, name](const std::string& v) {
                      char* end = nullptr;
                      errno = 0;
                      long value = std::strtol(v.c_str(), &end, 10);
                      if (v.empty() || *end != '\0' || errno != 0 || value < INT32_MIN ||
                          value > INT32_MAX) {
                        return "--" + name + ": '" + v + "' is not an integer";
                      }
                      *target = static_cast<int>(value);
                      return std::string();
                    },
                    std::to_string(*target)});
}

void Flags::AddDouble(const std::string& name, const std::string& help, double* target) {
  std::ostringstream def;
  def << *target;
  flags_.push_back({name, help, "X",
                    [target, name](const std::string& v) {
                      char* end = nullptr;
                      double value = std::strtod(v.c_str(), &end);
                      if (v.empty() || *end != '\0' || !std::isfinite(value)) {
                        return "--" + name + ": '" + v + "' is not a finite number";
                      }
                      *target = value;
                      return std::string();
                    },
                    def.str()});
}

void Flags::AddBool(const std::string& name, const std::string& help, bool* target) {
  flags_.push_back({name, help, "",
                    [target](const std::string&) {
                      *target = true;
                      return std::string();
                    },
                    ""});
}

void Flags::AllowPositional(const std::string& name, const std::string& help,
                            std::vector<std::string>* target) {
  positional_name_ = name;
  positional_help_ = help;
  positional_ = target;
}

std::string Flags::Parse(int argc, const char* const* argv) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0 || arg == "--") {
      if (positional_ != nullptr) {
        positional_->push_back(arg);
        continue;
      }
      return "unexpected argument '" + arg + "'";
    }
    std::string name = arg.substr(2);
    std::string value;
    bool has_value = false;
    if (auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_value = true;
    }
    const Flag* flag = nullptr;
    for (const auto& f : flags_) {
      if (f.name == name) flag = &f;
    }
    if (flag == nullptr) return "unknown flag '--" + name + "' (see --help)";
    if (flag->kind.empty()) {
      if (has_value) return "--" + name + " takes no value";
    } else if (!has_value) {
      if (i + 1 >= argc) return "--" + name + " needs a value";
      value = argv[++i];
    }
    std::string error = flag->set(value);
    if (!error.empty()) return error;
  }
  return {};
}

std::string Flags::Usage(const std::string& program, const std::string& summary) const {
  std::ostringstream out;
  out << "Usage: " << program << " [flags]";
  if (positional_ != nullptr) out << " " << positional_name_;
  out << "\n\n" << summary << "\n\nFlags:\n";
  for (const auto& f : flags_) {
    std::string left = "  --" + f.name + (f.kind.empty() ? "" : " " + f.kind);
    out << left;
    for (std::size_t i = left.size(); i < 28; ++i) out << ' ';
    out << ' ' << f.help;
    if (!f.kind.empty() && !f.default_text.empty()) out << " (default: " << f.default_text << ")";
    out << "\n";
  }
  if (positional_ != nullptr) out << "\n  " << positional_name_ << ": " << positional_help_ << "\n";
  return out.str();
}

}  // namespace tentacle::app
