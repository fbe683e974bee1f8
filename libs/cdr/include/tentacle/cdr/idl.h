// The subset of OMG IDL 4 that Tentacle's idl/*.idl use, parsed at run time into a type model, so
// a CDR payload can be decoded from the IDL text alone (an MCAP schema with encoding `omgidl`):
// modules, structs (with single inheritance and forward declarations), enums (with @value),
// consts with integer arithmetic, typedefs, fixed arrays (`float intensity[8]`, dimensions may
// name consts), bounded and unbounded strings and sequences, and every IDL primitive type but
// wchar, wstring, long double and fixed. Annotations are read and ignored except @key (kept),
// @value (used) and the ones that change the wire format (@optional, @external, @mutable,
// @extensibility(MUTABLE), @bit_bound other than 32), which are refused, as are unions, bitsets
// and bitmasks. Preprocessor lines are skipped: the text must have its includes resolved, or be
// added file by file in include order. No middleware, no generated code.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace tentacle::cdr {

/// Bad or unsupported IDL: "<source>:<line>:<column>: <what>", or "<what>" naming the type when
/// no position applies (a type that is unknown, declared but never defined, ...).
class IdlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Primitive {
  kBool,
  kOctet,
  kChar,
  kInt8,
  kUint8,
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kInt64,
  kUint64,
  kFloat32,
  kFloat64,
};

/// Bytes of `p` on the wire (also its CDR alignment, before the encoding's cap).
std::size_t SizeOf(Primitive p);

struct Type;

struct Field {
  std::string name;
  const Type* type = nullptr;
  bool key = false;  ///< @key: part of the instance key (no effect on the payload)
};

struct Enumerator {
  std::string name;
  std::uint32_t value = 0;
};

struct Type {
  enum class Kind { kPrimitive, kString, kSequence, kArray, kEnum, kStruct };
  Kind kind = Kind::kPrimitive;
  Primitive primitive = Primitive::kBool;  ///< kPrimitive
  /// kString, kSequence: the bound (0: unbounded); kArray: the length (>= 1).
  std::uint32_t bound = 0;
  const Type* element = nullptr;  ///< kSequence, kArray
  std::string name;               ///< kEnum, kStruct: fully qualified ("tentacle::msg::Header")
  std::vector<Enumerator> enumerators;  ///< kEnum
  std::vector<Field> fields;            ///< kStruct, the base's first
  bool defined = true;                  ///< false for a struct only forward-declared so far
};

/// A set of IDL definitions, from one or more texts. Types live as long as the Schema.
class Schema {
 public:
  Schema();
  ~Schema();
  Schema(const Schema&) = delete;
  Schema& operator=(const Schema&) = delete;
  Schema(Schema&&) noexcept;
  Schema& operator=(Schema&&) noexcept;

  /// Parses `text` and adds its definitions (later texts may use earlier ones). `source` names
  /// the text in errors. Throws IdlError; the definitions before the error stay added.
  void Parse(std::string_view text, std::string_view source);

  /// The struct or enum named `name`: fully qualified with `::` or `/` separators, a leading `::`
  /// optional ("tentacle::msg::EmgFrame", "tentacle/msg/EmgFrame"); null when there is none.
  const Type* Find(std::string_view name) const;
  /// Like Find, but an IdlError naming the type and the structs there are when there is none, or
  /// when it is not a struct, or when it (or a struct it holds) is only forward-declared.
  const Type& Struct(std::string_view name) const;

  /// Fully qualified names of every struct defined, in definition order.
  std::vector<std::string> StructNames() const;
  /// The value of an integer const (`kMaxEmgChannels`), fully qualified; false when none.
  bool IntegerConst(std::string_view name, std::int64_t* value) const;

  struct Impl;  // the definitions, filled by the parser in idl.cc

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace tentacle::cdr
