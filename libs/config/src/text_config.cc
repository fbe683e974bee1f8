// Protobuf text format with strict errors.
#include "tentacle/config/text_config.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <google/protobuf/descriptor.h>
#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>

namespace tentacle::config {
namespace {

class Collector final : public google::protobuf::io::ErrorCollector {
 public:
  explicit Collector(std::string source) : source_(std::move(source)) {}
  void AddError(int line, google::protobuf::io::ColumnNumber column,
                const std::string& message) override {
    if (!first_.empty()) return;
    // Protobuf counts lines and columns from 0.
    first_ = source_ + ":" + std::to_string(line + 1) + ":" + std::to_string(column + 1) + ": " +
             message;
    line_ = line;
  }
  int line() const { return line_; }
  void AddWarning(int, google::protobuf::io::ColumnNumber, const std::string&) override {}
  const std::string& first() const { return first_; }

 private:
  std::string source_;
  std::string first_;
  int line_ = -1;
};

// The field a line of text format sets ("  rest_level: 5" -> "rest_level"), for errors on values
// whose protobuf message does not name it.
std::string FieldOnLine(const std::string& text, int line) {
  std::istringstream in(text);
  std::string current;
  for (int i = 0; i <= line && std::getline(in, current); ++i) {
  }
  std::size_t begin = current.find_first_not_of(" \t");
  if (begin == std::string::npos) return {};
  std::size_t end = begin;
  while (end < current.size() &&
         (std::isalnum(static_cast<unsigned char>(current[end])) != 0 || current[end] == '_')) {
    ++end;
  }
  return current.substr(begin, end - begin);
}

// The path of the first float or double field of `message` that holds NaN or an infinity
// ("detector.k", "phases[2].duration_s"), with its value; empty when there is none.
std::string FirstNonFinite(const google::protobuf::Message& message, const std::string& prefix) {
  using google::protobuf::FieldDescriptor;
  const auto* reflection = message.GetReflection();
  std::vector<const FieldDescriptor*> fields;
  reflection->ListFields(message, &fields);
  for (const FieldDescriptor* field : fields) {
    const std::string name = prefix + field->name();
    const int count = field->is_repeated() ? reflection->FieldSize(message, field) : 1;
    for (int i = 0; i < count; ++i) {
      const std::string where = field->is_repeated() ? name + "[" + std::to_string(i) + "]" : name;
      double value = 0.0;
      switch (field->cpp_type()) {
        case FieldDescriptor::CPPTYPE_DOUBLE:
          value = field->is_repeated() ? reflection->GetRepeatedDouble(message, field, i)
                                       : reflection->GetDouble(message, field);
          break;
        case FieldDescriptor::CPPTYPE_FLOAT:
          value = field->is_repeated() ? reflection->GetRepeatedFloat(message, field, i)
                                       : reflection->GetFloat(message, field);
          break;
        case FieldDescriptor::CPPTYPE_MESSAGE: {
          const auto& child = field->is_repeated()
                                  ? reflection->GetRepeatedMessage(message, field, i)
                                  : reflection->GetMessage(message, field);
          const std::string inner = FirstNonFinite(child, where + ".");
          if (!inner.empty()) return inner;
          continue;
        }
        default:
          continue;
      }
      if (!std::isfinite(value)) return where + " is " + FormatValue(value);
    }
  }
  return {};
}

}  // namespace

void ParseText(const std::string& text, const std::string& source,
               google::protobuf::Message& message) {
  message.Clear();
  Collector collector(source);
  google::protobuf::TextFormat::Parser parser;
  parser.RecordErrorsTo(&collector);
  parser.AllowUnknownField(false);
  parser.AllowUnknownExtension(false);
  if (!parser.ParseFromString(text, &message)) {
    if (collector.first().empty()) {
      throw ConfigError(source + ": cannot be parsed as " + message.GetTypeName());
    }
    std::string error = collector.first();
    const std::string field = FieldOnLine(text, collector.line());
    if (!field.empty() && error.find('"' + field + '"') == std::string::npos) {
      error += " (field '" + field + "' of " + message.GetTypeName() + ")";
    }
    throw ConfigError(error);
  }
  // Text format reads "nan" and "inf" as numbers; no setting of ours means either.
  const std::string non_finite = FirstNonFinite(message, "");
  if (!non_finite.empty()) {
    throw ConfigError(source + ": " + non_finite + ", not a finite number (" +
                      message.GetTypeName() + ")");
  }
}

void LoadTextFile(const std::string& path, google::protobuf::Message& message) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot be read");
  std::stringstream buffer;
  buffer << in.rdbuf();
  ParseText(buffer.str(), path, message);
}

std::string ToText(const google::protobuf::Message& message) {
  std::string text;
  google::protobuf::TextFormat::PrintToString(message, &text);
  return text;
}

void SaveTextFile(const std::string& path, const google::protobuf::Message& message) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path target(path);
  if (target.has_parent_path()) fs::create_directories(target.parent_path(), ec);
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::trunc);
    if (!out) throw ConfigError(path + ": cannot be written");
    out << "# " << message.GetTypeName() << "\n" << ToText(message);
    if (!out.flush()) throw ConfigError(path + ": write failed");
  }
  fs::rename(temporary, target, ec);
  if (ec) throw ConfigError(path + ": cannot be replaced: " + ec.message());
}

std::string InFile(const std::string& path, const std::string& what) {
  if (path.empty() || what.rfind(path + ":", 0) == 0) return what;
  return path + ": " + what;
}

void RequireInRange(double value, const std::string& field, double low, double high) {
  if (!(value > low && value <= high)) {
    throw ConfigError(field + ": " + FormatValue(value) + " is outside (" + FormatValue(low) +
                      ", " + FormatValue(high) + "]");
  }
}

void ThrowIfInvalid(const std::string& problem, const google::protobuf::Message& settings) {
  if (!problem.empty()) throw ConfigError(settings.GetTypeName() + ": " + problem);
}

std::string FormatValue(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", value);
  return text;
}

}  // namespace tentacle::config
