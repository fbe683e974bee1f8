// Lines and fields of text data files (see lines.h).
#include "tentacle/textio/lines.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

namespace tentacle::textio {

namespace {

bool IsBlank(char c) { return c == ' ' || c == '\t'; }

// from_chars rejects the '+' that people and spreadsheets write.
std::string_view WithoutPlus(std::string_view field) {
  field = Trim(field);
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);
  return field;
}

}  // namespace

std::string_view Trim(std::string_view text) {
  while (!text.empty() && IsBlank(text.front())) text.remove_prefix(1);
  while (!text.empty() && (IsBlank(text.back()) || text.back() == '\r')) text.remove_suffix(1);
  return text;
}

std::vector<std::string_view> Split(std::string_view line, char separator) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t at = line.find(separator, start);
    fields.push_back(line.substr(start, at == std::string_view::npos ? at : at - start));
    if (at == std::string_view::npos) break;
    start = at + 1;
  }
  return fields;
}

std::vector<std::string_view> SplitWhitespace(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsBlank(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !IsBlank(line[i])) ++i;
    if (i > start) fields.push_back(line.substr(start, i - start));
  }
  return fields;
}

NumberKind ParseNumber(std::string_view field, double* value) {
  field = WithoutPlus(field);
  if (field.empty()) return NumberKind::kText;
  const char* end = field.data() + field.size();
  double parsed = 0.0;
  const auto [ptr, ec] = std::from_chars(field.data(), end, parsed, std::chars_format::general);
  if (ptr != end) return NumberKind::kText;
  if (ec == std::errc::result_out_of_range) {
    // Beyond double: strtod says which way (infinite, or a harmless zero for 1e-999).
    const std::string copy(field);
    *value = std::strtod(copy.c_str(), nullptr);
    return std::isfinite(*value) ? NumberKind::kNumber : NumberKind::kNonFinite;
  }
  if (ec != std::errc()) return NumberKind::kText;
  *value = parsed;
  return std::isfinite(parsed) ? NumberKind::kNumber : NumberKind::kNonFinite;
}

bool ParseInteger(std::string_view field, long* value) {
  field = WithoutPlus(field);
  if (field.empty()) return false;
  const char* end = field.data() + field.size();
  long parsed = 0;
  const auto [ptr, ec] = std::from_chars(field.data(), end, parsed, 10);
  if (ec != std::errc() || ptr != end) return false;
  *value = parsed;
  return true;
}

std::string Quote(std::string_view text, std::size_t max_chars) {
  std::string out = "'";
  for (const char c : text.substr(0, max_chars)) {
    out += static_cast<unsigned char>(c) < 0x20 ? '?' : c;
  }
  if (text.size() > max_chars) out += "...";
  return out + "'";
}

LineReader::LineReader(std::string_view text) : rest_(text) {
  if (rest_.substr(0, 3) == "\xEF\xBB\xBF") rest_.remove_prefix(3);
}

bool LineReader::Next(std::string_view* line) {
  if (rest_.empty()) return false;
  const std::size_t eol = rest_.find('\n');
  *line = rest_.substr(0, eol);
  rest_ = eol == std::string_view::npos ? std::string_view() : rest_.substr(eol + 1);
  ++number_;
  if (!line->empty() && line->back() == '\r') line->remove_suffix(1);
  return true;
}

void LineReader::NoteBlank() {
  if (first_blank_ == 0) first_blank_ = number_;
}

bool ReadWholeFile(const std::string& path, std::string* text, std::string* error) {
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::unique_ptr<std::FILE, Closer> file(std::fopen(path.c_str(), "rb"));
  if (!file) {
    *error = std::string("cannot open: ") + std::strerror(errno);
    return false;
  }
  text->clear();
  char buffer[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, file.get())) > 0) text->append(buffer, n);
  if (std::ferror(file.get()) != 0) {
    *error = std::string("cannot read: ") + std::strerror(errno);
    return false;
  }
  return true;
}

std::string XmlEscape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

}  // namespace tentacle::textio
