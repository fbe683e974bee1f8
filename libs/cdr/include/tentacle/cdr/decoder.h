// A generic CDR decoder driven by an IDL type model (idl.h): it turns one serialized sample (the
// 4-byte RTPS encapsulation header and the CDR body, as Fast DDS writes it and MCAP's `cdr`
// message encoding holds it) into a flat row of named columns, without generated code or DDS.
//
// Columns: a struct member is `name`, a nested one `header.source_time_ns`, an array element
// `intensity[3]` (`m[1][2]` for two dimensions), a sequence `endpoints.length` and then its
// elements `endpoints[0].topic`, ... Arrays and the fixed part of the type get their columns when
// the decoder is made; a sequence's elements get theirs the first time a payload holds that many,
// so columns() grows, and OrderedColumns() gives the IDL order whatever the order of discovery.
//
// Encodings: CDR_LE and CDR_BE (XCDR1, plain: what Fast DDS 2.9 with Fast CDR 1.x writes, 8-byte
// values aligned to 8) and PLAIN_CDR2_LE/BE (XCDR2 for final types: 8-byte values aligned to 4).
// Alignment is relative to the end of the encapsulation header. Parameter-list and delimited
// encodings (mutable and appendable types in XCDR2) are refused. Up to 3 bytes may follow the last
// field (the RTPS submessage's padding); more mean the schema does not fit the payload.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "tentacle/cdr/idl.h"

namespace tentacle::cdr {

/// A payload the type cannot decode: "<type>: <field>: offset N: <what>". offset() counts from the
/// first byte of the payload (the encapsulation header included); field() is the column name, or
/// "" for the header and the trailing bytes.
class DecodeError : public std::runtime_error {
 public:
  DecodeError(std::string type, std::string field, std::size_t offset, const std::string& what);
  const std::string& type() const { return type_; }
  const std::string& field() const { return field_; }
  std::size_t offset() const { return offset_; }

 private:
  std::string type_, field_;
  std::size_t offset_;
};

/// One decoded value. Strings and enum names point into the payload or the schema: valid while
/// both live (the row is meant to be formatted before the next payload is decoded).
struct Value {
  enum class Kind { kBool, kInt, kUint, kFloat32, kFloat64, kChar, kString, kEnum };
  Kind kind = Kind::kInt;
  std::int64_t integer = 0;            ///< kBool (0/1), kInt, kChar, kEnum (the number)
  std::uint64_t unsigned_integer = 0;  ///< kUint (octet, unsigned types)
  double real = 0.0;                   ///< kFloat32 (exactly the float), kFloat64
  std::string_view text;  ///< kString; kEnum: the enumerator's name, "" for an unknown number
};

struct Cell {
  std::uint32_t column = 0;
  Value value;
};

struct Column {
  std::string name;
  /// Sort key of the column's place in the IDL (member index, element index, ...).
  std::vector<std::uint32_t> order;
  /// An integer member whose name ends in `_time_ns` (or an element of one): a time in ns.
  bool time_ns = false;
};

/// How a value reads in text (a CSV cell): integers in decimal, floats as the shortest text that
/// reads back to the same float or double, booleans 0/1, enums as their name (or the number when
/// `enum_numbers`, or when the number is not one of the enum's), chars and strings as they are.
void AppendText(const Value& value, bool enum_numbers, std::string& out);

class Decoder {
 public:
  /// At most this many columns in a row (sequences and arrays included); beyond is a DecodeError
  /// (or an IdlError for a type whose fixed part alone has more).
  static constexpr std::size_t kMaxColumns = 1 << 16;

  /// A decoder of struct `type_name` of `schema` (which must outlive it). IdlError when the type
  /// is unknown, not a struct, not completely defined, or has more than kMaxColumns columns.
  Decoder(const Schema& schema, std::string_view type_name);
  ~Decoder();
  Decoder(const Decoder&) = delete;
  Decoder& operator=(const Decoder&) = delete;

  /// Decodes one payload into `row` (cleared first; cells in IDL order, one per column present in
  /// this payload). Throws DecodeError; `row` then holds what came before the error. Allocates
  /// only when the row's capacity or a sequence longer than any before requires it.
  void Decode(const std::uint8_t* data, std::size_t size, std::vector<Cell>& row);

  const std::string& type_name() const;
  const std::vector<Column>& columns() const;
  /// Indices into columns() in IDL order.
  std::vector<std::uint32_t> OrderedColumns() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tentacle::cdr
