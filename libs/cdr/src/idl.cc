// The IDL parser: a tokenizer and a recursive-descent parser of the subset idl.h describes,
// resolving names through the enclosing modules as IDL does (innermost scope first).
#include "tentacle/cdr/idl.h"

#include <cctype>
#include <deque>
#include <limits>
#include <utility>

namespace tentacle::cdr {

std::size_t SizeOf(Primitive p) {
  switch (p) {
    case Primitive::kBool:
    case Primitive::kOctet:
    case Primitive::kChar:
    case Primitive::kInt8:
    case Primitive::kUint8:
      return 1;
    case Primitive::kInt16:
    case Primitive::kUint16:
      return 2;
    case Primitive::kInt32:
    case Primitive::kUint32:
    case Primitive::kFloat32:
      return 4;
    case Primitive::kInt64:
    case Primitive::kUint64:
    case Primitive::kFloat64:
      return 8;
  }
  return 1;
}

namespace {

// Bounds and array lengths beyond this are refused: no payload of ours comes near, and a typo
// (or a fuzzer) must not make the decoder lay out billions of columns.
constexpr std::int64_t kMaxDimension = 1 << 20;

struct Token {
  enum class Kind { kEnd, kIdent, kInt, kFloat, kString, kChar, kPunct };
  Kind kind = Kind::kEnd;
  std::string text;
  std::uint64_t integer = 0;
  int line = 1, column = 1;
};

struct ConstValue {
  bool is_integer = true;
  std::int64_t integer = 0;
};

}  // namespace

struct Schema::Impl {
  std::deque<Type> types;  // stable addresses
  std::map<std::string, Type*> named;
  std::map<std::string, const Type*> typedefs;
  std::map<std::string, ConstValue> consts;
  std::vector<std::string> struct_order;

  // Primitive, string and composite types made on the way (sequence<...>, arrays, string<N>).
  const Type* Make(Type t) {
    types.push_back(std::move(t));
    return &types.back();
  }
};

namespace {

bool IsIdentStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool IsIdentChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

class Parser {
 public:
  Parser(Schema::Impl& schema, std::string_view text, std::string_view source)
      : schema_(schema), text_(text), source_(source) {
    Advance();
  }

  void ParseSpecification() {
    while (token_.kind != Token::Kind::kEnd) ParseDefinition();
  }

 private:
  [[noreturn]] void Fail(const Token& at, const std::string& what) const {
    throw IdlError(std::string(source_) + ":" + std::to_string(at.line) + ":" +
                   std::to_string(at.column) + ": " + what);
  }
  [[noreturn]] void Fail(const std::string& what) const { Fail(token_, what); }

  static std::string Describe(const Token& t) {
    switch (t.kind) {
      case Token::Kind::kEnd:
        return "the end of the text";
      case Token::Kind::kString:
        return "a string literal";
      default:
        return "'" + t.text + "'";
    }
  }

  // --- tokenizer ---------------------------------------------------------------------------

  void SkipSpaceAndComments() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
        line_start_ = ++pos_;
        at_line_start_ = true;
      } else if (std::isspace(static_cast<unsigned char>(c))) {
        ++pos_;
      } else if (c == '#' && at_line_start_) {
        // Preprocessor line (#include, #pragma, include guards): the text comes resolved.
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      } else if (text_.compare(pos_, 2, "//") == 0) {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      } else if (text_.compare(pos_, 2, "/*") == 0) {
        const Token start = Here();
        const std::size_t end = text_.find("*/", pos_ + 2);
        if (end == std::string_view::npos) Fail(start, "comment is never closed");
        for (std::size_t i = pos_; i < end; ++i) {
          if (text_[i] == '\n') {
            ++line_;
            line_start_ = i + 1;
          }
        }
        pos_ = end + 2;
      } else {
        return;
      }
    }
  }

  Token Here() const {
    Token t;
    t.line = line_;
    t.column = static_cast<int>(pos_ - line_start_) + 1;
    return t;
  }

  void Advance() {
    SkipSpaceAndComments();
    at_line_start_ = false;
    Token t = Here();
    if (pos_ >= text_.size()) {
      t.kind = Token::Kind::kEnd;
      token_ = t;
      return;
    }
    const std::size_t start = pos_;
    const char c = text_[pos_];
    if (IsIdentStart(c)) {
      while (pos_ < text_.size() && IsIdentChar(text_[pos_])) ++pos_;
      t.kind = Token::Kind::kIdent;
    } else if (std::isdigit(static_cast<unsigned char>(c))) {
      LexNumber(t);
    } else if (c == '"' || c == '\'') {
      ++pos_;
      while (pos_ < text_.size() && text_[pos_] != c && text_[pos_] != '\n') {
        if (text_[pos_] == '\\') ++pos_;
        ++pos_;
      }
      if (pos_ >= text_.size() || text_[pos_] != c) Fail(t, "literal is never closed");
      ++pos_;
      t.kind = c == '"' ? Token::Kind::kString : Token::Kind::kChar;
    } else if (text_.compare(pos_, 2, "::") == 0) {
      pos_ += 2;
      t.kind = Token::Kind::kPunct;
    } else if (std::string_view("{}();,<>[]=:@+-*/%~|&^").find(c) != std::string_view::npos) {
      ++pos_;
      t.kind = Token::Kind::kPunct;
    } else {
      Fail(t, std::string("unexpected character '") + c + "'");
    }
    t.text = std::string(text_.substr(start, pos_ - start));
    token_ = t;
  }

  void LexNumber(Token& t) {
    const std::size_t start = pos_;
    bool is_float = false;
    int base = 10;
    if (text_.compare(pos_, 2, "0x") == 0 || text_.compare(pos_, 2, "0X") == 0) {
      base = 16;
      pos_ += 2;
      while (pos_ < text_.size() && std::isxdigit(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    } else {
      while (pos_ < text_.size()) {
        const char d = text_[pos_];
        if (std::isdigit(static_cast<unsigned char>(d))) {
          ++pos_;
        } else if (d == '.' || d == 'e' || d == 'E') {
          is_float = true;
          ++pos_;
          if ((d == 'e' || d == 'E') && pos_ < text_.size() &&
              (text_[pos_] == '+' || text_[pos_] == '-')) {
            ++pos_;
          }
        } else {
          break;
        }
      }
      if (!is_float && pos_ - start > 1 && text_[start] == '0') base = 8;
    }
    while (pos_ < text_.size() &&
           std::string_view("dDfFlLuU").find(text_[pos_]) != std::string_view::npos) {
      is_float = is_float || text_[pos_] == 'd' || text_[pos_] == 'D';
      ++pos_;
    }
    if (pos_ < text_.size() && IsIdentChar(text_[pos_])) Fail(t, "malformed number");
    t.kind = is_float ? Token::Kind::kFloat : Token::Kind::kInt;
    if (!is_float) {
      const std::size_t digits_start = start + (base == 16 ? 2 : 0);
      std::uint64_t value = 0;
      for (std::size_t i = digits_start; i < pos_; ++i) {
        const char d = text_[i];
        if (std::string_view("lLuU").find(d) != std::string_view::npos) break;
        const int digit = std::isdigit(static_cast<unsigned char>(d))
                              ? d - '0'
                              : std::tolower(static_cast<unsigned char>(d)) - 'a' + 10;
        if (digit >= base) Fail(t, "malformed number");
        if (value > (std::numeric_limits<std::uint64_t>::max() - static_cast<unsigned>(digit)) /
                        static_cast<unsigned>(base)) {
          Fail(t, "integer literal out of range");
        }
        value = value * static_cast<unsigned>(base) + static_cast<unsigned>(digit);
      }
      if (base == 16 && pos_ == digits_start) Fail(t, "malformed number");
      t.integer = value;
    }
  }

  // --- helpers -----------------------------------------------------------------------------

  bool Is(std::string_view text) const {
    return (token_.kind == Token::Kind::kIdent || token_.kind == Token::Kind::kPunct) &&
           token_.text == text;
  }
  bool Accept(std::string_view text) {
    if (!Is(text)) return false;
    Advance();
    return true;
  }
  void Expect(std::string_view text) {
    if (!Accept(text)) Fail("expected '" + std::string(text) + "', found " + Describe(token_));
  }
  std::string ExpectIdent(const char* what) {
    if (token_.kind != Token::Kind::kIdent)
      Fail(std::string("expected ") + what + ", found " + Describe(token_));
    std::string name = token_.text;
    Advance();
    return name;
  }

  std::string Scope() const {
    std::string s;
    for (const auto& m : modules_) s += m + "::";
    return s;
  }

  // Looks `name` ("a::B", "::a::B" or "B") up from the current scope outwards.
  template <typename Map>
  auto Lookup(const Map& map, const std::string& name) const -> decltype(&map.begin()->second) {
    if (name.rfind("::", 0) == 0) {
      auto it = map.find(name.substr(2));
      return it == map.end() ? nullptr : &it->second;
    }
    for (std::size_t depth = modules_.size() + 1; depth-- > 0;) {
      std::string prefix;
      for (std::size_t i = 0; i < depth; ++i) prefix += modules_[i] + "::";
      auto it = map.find(prefix + name);
      if (it != map.end()) return &it->second;
    }
    return nullptr;
  }

  std::string ScopedName() {
    std::string name;
    if (Accept("::")) name = "::";
    name += ExpectIdent("a name");
    while (Accept("::")) name += "::" + ExpectIdent("a name");
    return name;
  }

  // Annotations before a definition or member; returns the ones that matter.
  struct Annotations {
    bool key = false;
    bool has_value = false;
    std::uint32_t value = 0;
  };
  Annotations ParseAnnotations() {
    Annotations a;
    while (Is("@")) {
      const Token at = token_;
      Advance();
      const std::string name = ScopedName();
      if (name == "optional" || name == "external" || name == "mutable") {
        Fail(at, "@" + name + " changes the wire format and is not supported");
      }
      if (!Accept("(")) {
        if (name == "key") a.key = true;
        continue;
      }
      if (name == "value") {
        const std::int64_t v = IntegerExpression();
        if (v < 0 || v > std::numeric_limits<std::uint32_t>::max()) {
          Fail(at, "@value out of range");
        }
        a.has_value = true;
        a.value = static_cast<std::uint32_t>(v);
        Expect(")");
        continue;
      }
      // Skip the arguments, noting the ones that change the encoding.
      std::string args;
      int depth = 1;
      while (depth > 0) {
        if (token_.kind == Token::Kind::kEnd) Fail(at, "annotation @" + name + " is never closed");
        if (Is("(")) ++depth;
        if (Is(")")) --depth;
        if (depth > 0) args += token_.text;
        Advance();
      }
      if (name == "key" && args != "FALSE" && args != "false") a.key = true;
      if (name == "extensibility" && args == "MUTABLE") {
        Fail(at, "@extensibility(MUTABLE) changes the wire format and is not supported");
      }
      if (name == "bit_bound" && args != "32") {
        Fail(at, "@bit_bound(" + args + ") is not supported (enums are 32-bit)");
      }
    }
    return a;
  }

  // --- const expressions: | ^ & + - * / % and unary - ~ over integers ----------------------

  std::int64_t IntegerExpression() {
    const Token at = token_;
    const ConstValue v = Expr(0);
    if (!v.is_integer) Fail(at, "expected an integer expression");
    return v.integer;
  }

  static int Precedence(const std::string& op) {
    if (op == "|") return 1;
    if (op == "^") return 2;
    if (op == "&") return 3;
    if (op == "+" || op == "-") return 4;
    if (op == "*" || op == "/" || op == "%") return 5;
    return -1;
  }

  ConstValue Expr(int min_precedence) {
    ConstValue left = Unary();
    while (token_.kind == Token::Kind::kPunct && Precedence(token_.text) > min_precedence) {
      const Token op = token_;
      Advance();
      const ConstValue right = Expr(Precedence(op.text));
      if (!left.is_integer || !right.is_integer) {
        left.is_integer = false;  // floating consts: value unused, only integers size things
        continue;
      }
      const std::int64_t a = left.integer, b = right.integer;
      if ((op.text == "/" || op.text == "%") && b == 0) Fail(op, "division by zero");
      if (op.text == "|") left.integer = a | b;
      if (op.text == "^") left.integer = a ^ b;
      if (op.text == "&") left.integer = a & b;
      if (op.text == "+")
        left.integer = static_cast<std::int64_t>(static_cast<std::uint64_t>(a) +
                                                 static_cast<std::uint64_t>(b));
      if (op.text == "-")
        left.integer = static_cast<std::int64_t>(static_cast<std::uint64_t>(a) -
                                                 static_cast<std::uint64_t>(b));
      if (op.text == "*")
        left.integer = static_cast<std::int64_t>(static_cast<std::uint64_t>(a) *
                                                 static_cast<std::uint64_t>(b));
      if (op.text == "/")
        left.integer = (a == std::numeric_limits<std::int64_t>::min() && b == -1) ? a : a / b;
      if (op.text == "%") left.integer = (b == -1) ? 0 : a % b;
    }
    return left;
  }

  ConstValue Unary() {
    if (Accept("-")) {
      ConstValue v = Unary();
      v.integer = static_cast<std::int64_t>(0 - static_cast<std::uint64_t>(v.integer));
      return v;
    }
    if (Accept("+")) return Unary();
    if (Accept("~")) {
      ConstValue v = Unary();
      v.integer = ~v.integer;
      return v;
    }
    if (Accept("(")) {
      ConstValue v = Expr(0);
      Expect(")");
      return v;
    }
    ConstValue v;
    switch (token_.kind) {
      case Token::Kind::kInt:
        v.integer = static_cast<std::int64_t>(token_.integer);
        Advance();
        return v;
      case Token::Kind::kFloat:
      case Token::Kind::kString:
      case Token::Kind::kChar:
        v.is_integer = false;
        Advance();
        return v;
      case Token::Kind::kIdent: {
        if (Is("TRUE") || Is("FALSE")) {
          v.integer = Is("TRUE") ? 1 : 0;
          Advance();
          return v;
        }
        const Token at = token_;
        const std::string name = ScopedName();
        const ConstValue* c = Lookup(schema_.consts, name);
        if (c == nullptr) {
          // An enumerator as a const's value: accepted, but it sizes nothing.
          v.is_integer = false;
          if (!IsEnumerator(name)) Fail(at, "unknown constant '" + name + "'");
          return v;
        }
        return *c;
      }
      default:
        Fail("expected a constant expression, found " + Describe(token_));
    }
  }

  bool IsEnumerator(const std::string& name) const {
    const std::size_t sep = name.rfind("::");
    const std::string last = sep == std::string::npos ? name : name.substr(sep + 2);
    for (const auto& [fq, type] : schema_.named) {
      if (type->kind != Type::Kind::kEnum) continue;
      for (const auto& e : type->enumerators) {
        if (e.name == last) return true;
      }
    }
    return false;
  }

  std::uint32_t Dimension(const char* what) {
    const Token at = token_;
    const std::int64_t v = IntegerExpression();
    if (v < 1 || v > kMaxDimension) {
      Fail(at, std::string(what) + " " + std::to_string(v) + " is not in 1.." +
                   std::to_string(kMaxDimension));
    }
    return static_cast<std::uint32_t>(v);
  }

  // --- types -------------------------------------------------------------------------------

  const Type* PrimitiveType(Primitive p) {
    Type t;
    t.kind = Type::Kind::kPrimitive;
    t.primitive = p;
    return schema_.Make(t);
  }

  const Type* TypeSpec() {
    const Token at = token_;
    if (Accept("unsigned")) {
      if (Accept("short")) return PrimitiveType(Primitive::kUint16);
      if (Accept("long")) {
        return PrimitiveType(Accept("long") ? Primitive::kUint64 : Primitive::kUint32);
      }
      Fail("expected 'short' or 'long' after 'unsigned', found " + Describe(token_));
    }
    if (Accept("long")) {
      if (Accept("long")) return PrimitiveType(Primitive::kInt64);
      if (Is("double")) Fail(at, "long double is not supported");
      return PrimitiveType(Primitive::kInt32);
    }
    static const std::pair<const char*, Primitive> kSimple[] = {
        {"short", Primitive::kInt16},    {"float", Primitive::kFloat32},
        {"double", Primitive::kFloat64}, {"boolean", Primitive::kBool},
        {"octet", Primitive::kOctet},    {"char", Primitive::kChar},
        {"int8", Primitive::kInt8},      {"uint8", Primitive::kUint8},
        {"int16", Primitive::kInt16},    {"uint16", Primitive::kUint16},
        {"int32", Primitive::kInt32},    {"uint32", Primitive::kUint32},
        {"int64", Primitive::kInt64},    {"uint64", Primitive::kUint64},
    };
    for (const auto& [word, p] : kSimple) {
      if (Accept(word)) return PrimitiveType(p);
    }
    for (const char* word : {"wchar", "wstring", "fixed", "any", "Object", "ValueBase"}) {
      if (Is(word)) Fail(std::string(word) + " is not supported");
    }
    if (Accept("string")) {
      Type t;
      t.kind = Type::Kind::kString;
      if (Accept("<")) {
        t.bound = Dimension("string bound");
        Expect(">");
      }
      return schema_.Make(t);
    }
    if (Accept("sequence")) {
      Expect("<");
      Type t;
      t.kind = Type::Kind::kSequence;
      t.element = TypeSpec();
      if (Accept(",")) t.bound = Dimension("sequence bound");
      Expect(">");
      return schema_.Make(t);
    }
    if (token_.kind != Token::Kind::kIdent && !Is("::")) {
      Fail("expected a type, found " + Describe(token_));
    }
    const std::string name = ScopedName();
    if (const auto* alias = Lookup(schema_.typedefs, name)) return *alias;
    if (const auto* named = Lookup(schema_.named, name)) return *named;
    Fail(at, "unknown type '" + name + "'");
  }

  // `name[2][3]`: arrays of arrays, the last dimension innermost.
  const Type* WithDimensions(const Type* element, std::vector<std::uint32_t> dims) {
    for (std::size_t i = dims.size(); i-- > 0;) {
      Type t;
      t.kind = Type::Kind::kArray;
      t.bound = dims[i];
      t.element = element;
      element = schema_.Make(t);
    }
    return element;
  }

  std::vector<std::uint32_t> Dimensions() {
    std::vector<std::uint32_t> dims;
    while (Accept("[")) {
      dims.push_back(Dimension("array length"));
      Expect("]");
    }
    return dims;
  }

  // --- definitions -------------------------------------------------------------------------

  void ParseDefinition() {
    const Annotations annotations = ParseAnnotations();
    (void)annotations;
    const Token at = token_;
    if (Accept("module")) {
      const std::string name = ExpectIdent("a module name");
      Expect("{");
      modules_.push_back(name);
      while (!Is("}")) {
        if (token_.kind == Token::Kind::kEnd) Fail(at, "module " + name + " is never closed");
        ParseDefinition();
      }
      Advance();
      modules_.pop_back();
      Expect(";");
    } else if (Accept("struct")) {
      ParseStruct(at);
    } else if (Accept("enum")) {
      ParseEnum(at);
    } else if (Accept("const")) {
      ParseConst();
    } else if (Accept("typedef")) {
      const Type* type = TypeSpec();
      do {
        const Token name_at = token_;
        const std::string name = Scope() + ExpectIdent("a typedef name");
        Declare(name_at, name);
        schema_.typedefs[name] = WithDimensions(type, Dimensions());
      } while (Accept(","));
      Expect(";");
    } else if (Is("union") || Is("bitset") || Is("bitmask") || Is("interface") || Is("valuetype")) {
      Fail(token_.text + " is not supported");
    } else if (Accept(";")) {
      // A stray ';' (as after some generators' closing braces): harmless.
    } else {
      Fail("expected a definition (module, struct, enum, const, typedef), found " +
           Describe(token_));
    }
  }

  void Declare(const Token& at, const std::string& name) {
    if (schema_.named.count(name) || schema_.typedefs.count(name) || schema_.consts.count(name)) {
      Fail(at, "'" + name + "' is defined twice");
    }
  }

  void ParseStruct(const Token& at) {
    const Token name_at = token_;
    const std::string name = Scope() + ExpectIdent("a struct name");
    Type* type = nullptr;
    if (auto it = schema_.named.find(name); it != schema_.named.end()) {
      if (it->second->kind != Type::Kind::kStruct || it->second->defined) {
        if (Is(";")) {  // a forward declaration after the definition: nothing to do
          Advance();
          return;
        }
        Fail(name_at, "'" + name + "' is defined twice");
      }
      type = it->second;
    } else {
      Declare(name_at, name);
      Type t;
      t.kind = Type::Kind::kStruct;
      t.name = name;
      t.defined = false;
      schema_.types.push_back(t);
      type = &schema_.types.back();
      schema_.named[name] = type;
    }
    if (Accept(";")) return;  // forward declaration
    if (Accept(":")) {
      const Token base_at = token_;
      const std::string base_name = ScopedName();
      Type* const* base = Lookup(schema_.named, base_name);
      if (base == nullptr || (*base)->kind != Type::Kind::kStruct || !(*base)->defined) {
        Fail(base_at, "unknown base struct '" + base_name + "'");
      }
      type->fields = (*base)->fields;
    }
    Expect("{");
    while (!Accept("}")) {
      if (token_.kind == Token::Kind::kEnd) Fail(at, "struct " + name + " is never closed");
      const Annotations a = ParseAnnotations();
      const Type* member_type = TypeSpec();
      if (member_type == type) Fail(name_at, "struct " + name + " contains itself");
      do {
        const Token member_at = token_;
        Field f;
        f.name = ExpectIdent("a member name");
        f.type = WithDimensions(member_type, Dimensions());
        f.key = a.key;
        for (const Field& other : type->fields) {
          if (other.name == f.name) Fail(member_at, "member '" + f.name + "' is declared twice");
        }
        type->fields.push_back(f);
      } while (Accept(","));
      Expect(";");
    }
    Expect(";");
    type->defined = true;
    schema_.struct_order.push_back(name);
  }

  void ParseEnum(const Token& at) {
    const Token name_at = token_;
    const std::string name = Scope() + ExpectIdent("an enum name");
    Declare(name_at, name);
    Type t;
    t.kind = Type::Kind::kEnum;
    t.name = name;
    Expect("{");
    std::uint32_t next = 0;
    while (!Accept("}")) {
      if (token_.kind == Token::Kind::kEnd) Fail(at, "enum " + name + " is never closed");
      const Annotations a = ParseAnnotations();
      Enumerator e;
      e.name = ExpectIdent("an enumerator");
      e.value = a.has_value ? a.value : next;
      next = e.value + 1;
      t.enumerators.push_back(e);
      if (!Accept(",")) {
        Expect("}");
        break;
      }
    }
    Expect(";");
    if (t.enumerators.empty()) Fail(at, "enum " + name + " has no enumerators");
    schema_.types.push_back(t);
    schema_.named[name] = &schema_.types.back();
  }

  void ParseConst() {
    TypeSpec();  // the const's type: its value is what matters here
    const Token name_at = token_;
    const std::string name = Scope() + ExpectIdent("a const name");
    Declare(name_at, name);
    Expect("=");
    schema_.consts[name] = Expr(0);
    Expect(";");
  }

  Schema::Impl& schema_;
  std::string_view text_, source_;
  std::size_t pos_ = 0, line_start_ = 0;
  int line_ = 1;
  bool at_line_start_ = true;
  Token token_;
  std::vector<std::string> modules_;
};

std::string Normalize(std::string_view name) {
  std::string out;
  for (std::size_t i = 0; i < name.size(); ++i) {
    if (name[i] == '/') {
      out += "::";
    } else {
      out += name[i];
    }
  }
  if (out.rfind("::", 0) == 0) out.erase(0, 2);
  return out;
}

void CheckDefined(const Type& type, const std::string& root, int depth) {
  if (depth > 64) throw IdlError("struct " + root + " nests more than 64 levels deep");
  switch (type.kind) {
    case Type::Kind::kStruct:
      if (!type.defined) {
        throw IdlError("struct " + type.name + " (used by " + root +
                       ") is declared but never defined");
      }
      for (const Field& f : type.fields) CheckDefined(*f.type, root, depth + 1);
      break;
    case Type::Kind::kSequence:
    case Type::Kind::kArray:
      CheckDefined(*type.element, root, depth + 1);
      break;
    default:
      break;
  }
}

}  // namespace

Schema::Schema() : impl_(std::make_unique<Impl>()) {}
Schema::~Schema() = default;
Schema::Schema(Schema&&) noexcept = default;
Schema& Schema::operator=(Schema&&) noexcept = default;

void Schema::Parse(std::string_view text, std::string_view source) {
  Parser(*impl_, text, source).ParseSpecification();
}

const Type* Schema::Find(std::string_view name) const {
  auto it = impl_->named.find(Normalize(name));
  return it == impl_->named.end() ? nullptr : it->second;
}

const Type& Schema::Struct(std::string_view name) const {
  const Type* type = Find(name);
  if (type == nullptr || type->kind != Type::Kind::kStruct) {
    std::string known;
    for (const auto& s : impl_->struct_order) known += (known.empty() ? "" : ", ") + s;
    throw IdlError("unknown type '" + std::string(name) + "' (the IDL defines " +
                   (known.empty() ? std::string("no struct") : known) + ")");
  }
  CheckDefined(*type, type->name, 0);
  return *type;
}

std::vector<std::string> Schema::StructNames() const { return impl_->struct_order; }

bool Schema::IntegerConst(std::string_view name, std::int64_t* value) const {
  auto it = impl_->consts.find(Normalize(name));
  if (it == impl_->consts.end() || !it->second.is_integer) return false;
  *value = it->second.integer;
  return true;
}

}  // namespace tentacle::cdr
