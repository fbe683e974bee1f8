// Lines and fields of text data files, for strict readers: every line is numbered so a reader can
// say which line of a lab's file is wrong, and numbers are parsed whole (a trailing "V", a comma
// decimal separator or an "inf" is an error the caller names, never a silently shortened value).
// No allocation beyond the vectors Split returns; no middleware.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace tentacle::textio {

/// `text` without leading spaces and tabs and without trailing spaces, tabs and carriage returns.
std::string_view Trim(std::string_view text);

/// The fields between `separator`s, untrimmed; "" gives one empty field, "a," two.
std::vector<std::string_view> Split(std::string_view line, char separator);
/// The runs of non-blank characters (blanks: spaces and tabs); "" gives none.
std::vector<std::string_view> SplitWhitespace(std::string_view line);

enum class NumberKind { kNumber, kNonFinite, kText };
/// Parses the whole trimmed `field` as a decimal floating-point number (a leading '+' allowed, no
/// hexadecimal); kNonFinite for "inf", "nan" and out-of-range values, which are written to
/// `value` all the same, kText for anything else (`value` then unchanged).
NumberKind ParseNumber(std::string_view field, double* value);
/// Parses the whole trimmed `field` as a decimal integer (a leading '+' allowed); false when it is
/// not one or does not fit a long.
bool ParseInteger(std::string_view field, long* value);

/// `text` in single quotes for an error message: at most `max_chars` characters (then "..."),
/// control characters shown as '?', so a binary file cannot garble a terminal.
std::string Quote(std::string_view text, std::size_t max_chars = 40);

/// `text` with &, <, > and " escaped, for XML text and attribute values (the governance and
/// permissions documents, the report's SVG figures).
std::string XmlEscape(std::string_view text);

/// The lines of a text held in memory, numbered from 1, without their '\n' or "\r\n"; a final
/// '\n' does not start another line, and a UTF-8 byte order mark is not part of the first line.
class LineReader {
 public:
  explicit LineReader(std::string_view text);
  /// The next line into `line`; false at the end of the text.
  bool Next(std::string_view* line);
  /// Number of the line Next() returned last (0 before the first).
  std::size_t number() const { return number_; }

  /// Blank lines are allowed only at the end of the data (inside it they would shift every later
  /// sample in time unnoticed): NoteBlank() remembers the first, first_blank() returns its
  /// number (0: none seen).
  void NoteBlank();
  std::size_t first_blank() const { return first_blank_; }

 private:
  std::string_view rest_;
  std::size_t number_ = 0;
  std::size_t first_blank_ = 0;
};

/// The whole content of the file at `path` into `text`; false with `error` set to the reason
/// ("cannot open: No such file or directory", "cannot read: ...") otherwise.
bool ReadWholeFile(const std::string& path, std::string* text, std::string* error);

}  // namespace tentacle::textio
