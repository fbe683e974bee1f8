// The decoder: the type is laid out once as a tree of slots (one per column, sequences growing
// theirs on demand), and each payload is a walk of that tree reading the CDR stream in order.
#include "tentacle/cdr/decoder.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <map>
#include <utility>

namespace tentacle::cdr {

namespace {

std::string ErrorText(const std::string& type, const std::string& field, std::size_t offset,
                      const std::string& what) {
  std::string text = type + ": ";
  if (!field.empty()) text += field + ": ";
  return text + "offset " + std::to_string(offset) + ": " + what;
}

bool EndsWith(const std::string& s, std::string_view suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix.data(), suffix.size()) == 0;
}

bool IsInteger(const Type& t) {
  if (t.kind != Type::Kind::kPrimitive) return false;
  switch (t.primitive) {
    case Primitive::kInt8:
    case Primitive::kUint8:
    case Primitive::kInt16:
    case Primitive::kUint16:
    case Primitive::kInt32:
    case Primitive::kUint32:
    case Primitive::kInt64:
    case Primitive::kUint64:
    case Primitive::kOctet:
      return true;
    default:
      return false;
  }
}

struct TooManyColumns {};

struct Slot {
  const Type* type = nullptr;
  std::uint32_t column = 0;    // a leaf's column; a sequence's length column
  std::vector<Slot> children;  // struct members, array elements
  // Sequences: elements laid out so far, and what the next ones are named after.
  std::vector<std::unique_ptr<Slot>> elements;
  std::string name;
  std::vector<std::uint32_t> order;
  bool time_ns = false;
};

}  // namespace

DecodeError::DecodeError(std::string type, std::string field, std::size_t offset,
                         const std::string& what)
    : std::runtime_error(ErrorText(type, field, offset, what)),
      type_(std::move(type)),
      field_(std::move(field)),
      offset_(offset) {}

struct Decoder::Impl {
  const Schema* schema = nullptr;
  std::string type_name;
  std::vector<Column> columns;
  Slot root;
  std::map<const Type*, std::size_t> min_sizes;

  // Per payload.
  const std::uint8_t* data = nullptr;
  std::size_t size = 0, pos = 0;
  bool big_endian = false;
  std::size_t max_align = 8;

  std::uint32_t AddColumn(const std::string& name, const std::vector<std::uint32_t>& order,
                          bool time_ns) {
    if (columns.size() >= kMaxColumns) throw TooManyColumns{};
    columns.push_back({name, order, time_ns});
    return static_cast<std::uint32_t>(columns.size() - 1);
  }

  void Layout(const Type& type, const std::string& name, const std::vector<std::uint32_t>& order,
              bool time_ns, Slot& slot) {
    slot.type = &type;
    switch (type.kind) {
      case Type::Kind::kPrimitive:
      case Type::Kind::kString:
      case Type::Kind::kEnum:
        slot.column = AddColumn(name, order, time_ns && IsInteger(type));
        break;
      case Type::Kind::kStruct:
        for (std::uint32_t k = 0; k < type.fields.size(); ++k) {
          const Field& f = type.fields[k];
          std::vector<std::uint32_t> child_order = order;
          child_order.push_back(k);
          slot.children.emplace_back();
          Layout(*f.type, name.empty() ? f.name : name + "." + f.name, child_order,
                 EndsWith(f.name, "_time_ns"), slot.children.back());
        }
        break;
      case Type::Kind::kArray:
        for (std::uint32_t i = 0; i < type.bound; ++i) {
          std::vector<std::uint32_t> child_order = order;
          child_order.push_back(i);
          slot.children.emplace_back();
          Layout(*type.element, name + "[" + std::to_string(i) + "]", child_order, time_ns,
                 slot.children.back());
        }
        break;
      case Type::Kind::kSequence: {
        std::vector<std::uint32_t> length_order = order;
        length_order.push_back(0);
        slot.column = AddColumn(name + ".length", length_order, false);
        slot.name = name;
        slot.order = order;
        slot.time_ns = time_ns;
        break;
      }
    }
  }

  // Fewest bytes a value of `type` takes (padding aside): bounds a sequence length by what is left.
  std::size_t MinSize(const Type& type) {
    if (auto it = min_sizes.find(&type); it != min_sizes.end()) return it->second;
    std::size_t n = 0;
    switch (type.kind) {
      case Type::Kind::kPrimitive:
        n = SizeOf(type.primitive);
        break;
      case Type::Kind::kString:
      case Type::Kind::kSequence:
      case Type::Kind::kEnum:
        n = 4;
        break;
      case Type::Kind::kArray:
        n = type.bound * MinSize(*type.element);
        break;
      case Type::Kind::kStruct:
        for (const Field& f : type.fields) n += MinSize(*f.type);
        break;
    }
    min_sizes[&type] = n;
    return n;
  }

  [[noreturn]] void Fail(const Slot* slot, std::size_t offset, const std::string& what) const {
    throw DecodeError(type_name, slot == nullptr ? std::string() : columns[slot->column].name,
                      offset, what);
  }

  // Where a value of `alignment` (capped by the encoding) starts, or the end when it would start
  // beyond: the offset errors name.
  std::size_t Start(std::size_t alignment) const {
    const std::size_t a = std::min(alignment, max_align);
    return std::min(pos + (a - (pos - 4) % a) % a, size);
  }

  // Aligns to `alignment` and checks `n` bytes follow; a truncation is named from the end of the
  // previous value, padding included in what it needs.
  const std::uint8_t* Take(const Slot& slot, std::size_t alignment, std::size_t n) {
    const std::size_t a = std::min(alignment, max_align);
    const std::size_t aligned = pos + (a - (pos - 4) % a) % a;
    if (aligned > size || size - aligned < n) {
      Fail(&slot, pos,
           "truncated: needs " + std::to_string(aligned - pos + n) + " bytes, " +
               std::to_string(size - pos) + " remain");
    }
    pos = aligned + n;
    return data + aligned;
  }

  std::uint64_t ReadUnsigned(const Slot& slot, std::size_t n) {
    const std::uint8_t* p = Take(slot, n, n);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t shift = big_endian ? (n - 1 - i) * 8 : i * 8;
      v |= static_cast<std::uint64_t>(p[i]) << shift;
    }
    return v;
  }

  static std::int64_t SignExtend(std::uint64_t v, std::size_t n) {
    if (n == 8) return static_cast<std::int64_t>(v);
    const std::uint64_t sign = std::uint64_t{1} << (n * 8 - 1);
    return static_cast<std::int64_t>((v ^ sign) - sign);
  }

  void Primitive(const Slot& slot, std::vector<Cell>& row) {
    Cell cell;
    cell.column = slot.column;
    Value& v = cell.value;
    const std::size_t n = SizeOf(slot.type->primitive);
    const std::size_t at = Start(n);
    const std::uint64_t raw = ReadUnsigned(slot, n);
    switch (slot.type->primitive) {
      case Primitive::kBool:
        if (raw > 1) Fail(&slot, at, "boolean byte " + std::to_string(raw) + " is neither 0 nor 1");
        v.kind = Value::Kind::kBool;
        v.integer = static_cast<std::int64_t>(raw);
        break;
      case Primitive::kChar:
        v.kind = Value::Kind::kChar;
        v.integer = static_cast<std::int64_t>(raw);
        if (raw != 0) v.text = std::string_view(reinterpret_cast<const char*>(data + pos - 1), 1);
        break;
      case Primitive::kInt8:
      case Primitive::kInt16:
      case Primitive::kInt32:
      case Primitive::kInt64:
        v.kind = Value::Kind::kInt;
        v.integer = SignExtend(raw, n);
        break;
      case Primitive::kOctet:
      case Primitive::kUint8:
      case Primitive::kUint16:
      case Primitive::kUint32:
      case Primitive::kUint64:
        v.kind = Value::Kind::kUint;
        v.unsigned_integer = raw;
        break;
      case Primitive::kFloat32: {
        const auto bits = static_cast<std::uint32_t>(raw);
        float f;
        std::memcpy(&f, &bits, sizeof f);
        v.kind = Value::Kind::kFloat32;
        v.real = static_cast<double>(f);
        break;
      }
      case Primitive::kFloat64: {
        double d;
        std::memcpy(&d, &raw, sizeof d);
        v.kind = Value::Kind::kFloat64;
        v.real = d;
        break;
      }
    }
    row.push_back(cell);
  }

  void Walk(Slot& slot, std::vector<Cell>& row) {
    const Type& type = *slot.type;
    switch (type.kind) {
      case Type::Kind::kPrimitive:
        Primitive(slot, row);
        return;
      case Type::Kind::kEnum: {
        const auto number = static_cast<std::uint32_t>(ReadUnsigned(slot, 4));
        Cell cell;
        cell.column = slot.column;
        cell.value.kind = Value::Kind::kEnum;
        cell.value.integer = number;
        for (const Enumerator& e : type.enumerators) {
          if (e.value == number) {
            cell.value.text = e.name;
            break;
          }
        }
        row.push_back(cell);
        return;
      }
      case Type::Kind::kString: {
        const std::size_t at = Start(4);
        const auto length = static_cast<std::uint32_t>(ReadUnsigned(slot, 4));
        Cell cell;
        cell.column = slot.column;
        cell.value.kind = Value::Kind::kString;
        if (length > 0) {  // 0 is not CDR, but some writers send it for ""
          const std::uint8_t* p = Take(slot, 1, length);
          if (p[length - 1] != 0) Fail(&slot, at, "string is not NUL-terminated");
          if (type.bound != 0 && length - 1 > type.bound) {
            Fail(&slot, at,
                 "string of " + std::to_string(length - 1) + " characters exceeds its bound " +
                     std::to_string(type.bound));
          }
          cell.value.text = std::string_view(reinterpret_cast<const char*>(p), length - 1);
        }
        row.push_back(cell);
        return;
      }
      case Type::Kind::kStruct:
      case Type::Kind::kArray:
        for (Slot& child : slot.children) Walk(child, row);
        return;
      case Type::Kind::kSequence: {
        const std::size_t at = Start(4);
        const auto length = static_cast<std::uint32_t>(ReadUnsigned(slot, 4));
        if (type.bound != 0 && length > type.bound) {
          Fail(&slot, at,
               "sequence of " + std::to_string(length) + " elements exceeds its bound " +
                   std::to_string(type.bound));
        }
        const std::size_t least = MinSize(*type.element);
        if ((least > 0 && length > (size - pos) / least) || (least == 0 && length > kMaxColumns)) {
          Fail(&slot, at,
               "truncated: a sequence of " + std::to_string(length) + " elements needs at least " +
                   std::to_string(std::uint64_t{length} * least) + " bytes, " +
                   std::to_string(size - pos) + " remain");
        }
        while (slot.elements.size() < length) {
          const auto i = static_cast<std::uint32_t>(slot.elements.size());
          std::vector<std::uint32_t> order = slot.order;
          order.push_back(i + 1);
          auto element = std::make_unique<Slot>();
          try {
            Layout(*type.element, slot.name + "[" + std::to_string(i) + "]", order, slot.time_ns,
                   *element);
          } catch (const TooManyColumns&) {
            Fail(&slot, at, "more than " + std::to_string(kMaxColumns) + " columns");
          }
          slot.elements.push_back(std::move(element));
        }
        Cell cell;
        cell.column = slot.column;
        cell.value.kind = Value::Kind::kUint;
        cell.value.unsigned_integer = length;
        row.push_back(cell);
        for (std::uint32_t i = 0; i < length; ++i) Walk(*slot.elements[i], row);
        return;
      }
    }
  }
};

Decoder::Decoder(const Schema& schema, std::string_view type_name)
    : impl_(std::make_unique<Impl>()) {
  const Type& type = schema.Struct(type_name);
  impl_->schema = &schema;
  impl_->type_name = type.name;
  try {
    impl_->Layout(type, "", {}, false, impl_->root);
  } catch (const TooManyColumns&) {
    throw IdlError("struct " + type.name + " has more than " + std::to_string(kMaxColumns) +
                   " columns");
  }
}

Decoder::~Decoder() = default;

void Decoder::Decode(const std::uint8_t* data, std::size_t size, std::vector<Cell>& row) {
  Impl& d = *impl_;
  row.clear();
  if (size < 4) {
    throw DecodeError(d.type_name, "", 0,
                      "payload of " + std::to_string(size) +
                          " bytes is shorter than its 4-byte encapsulation header");
  }
  const unsigned id = static_cast<unsigned>(data[0]) << 8 | data[1];
  switch (id) {
    case 0x0000:  // CDR_BE
    case 0x0001:  // CDR_LE
      d.max_align = 8;
      break;
    case 0x0006:  // PLAIN_CDR2_BE
    case 0x0007:  // PLAIN_CDR2_LE
      d.max_align = 4;
      break;
    default: {
      static const std::pair<unsigned, const char*> kNames[] = {
          {0x0002, "PL_CDR_BE"},         {0x0003, "PL_CDR_LE"},  {0x0008, "DELIMITED_CDR2_BE"},
          {0x0009, "DELIMITED_CDR2_LE"}, {0x000a, "PL_CDR2_BE"}, {0x000b, "PL_CDR2_LE"},
      };
      std::string name;
      for (const auto& [value, text] : kNames) {
        if (value == id) name = std::string(" (") + text + ")";
      }
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%04x", id);
      throw DecodeError(d.type_name, "", 0,
                        std::string("encapsulation ") + hex + name +
                            " is not supported (only CDR_LE/BE and PLAIN_CDR2_LE/BE)");
    }
  }
  d.big_endian = (id & 1) == 0;
  d.data = data;
  d.size = size;
  d.pos = 4;
  d.Walk(d.root, row);
  if (size - d.pos > 3) {
    throw DecodeError(d.type_name, "", d.pos,
                      std::to_string(size - d.pos) +
                          " bytes follow the last field (the schema does not describe this "
                          "payload)");
  }
}

const std::string& Decoder::type_name() const { return impl_->type_name; }

const std::vector<Column>& Decoder::columns() const { return impl_->columns; }

std::vector<std::uint32_t> Decoder::OrderedColumns() const {
  std::vector<std::uint32_t> order(impl_->columns.size());
  for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  const auto& columns = impl_->columns;
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return columns[a].order < columns[b].order;
  });
  return order;
}

void AppendText(const Value& value, bool enum_numbers, std::string& out) {
  char buffer[64];
  std::to_chars_result r{buffer, std::errc()};
  switch (value.kind) {
    case Value::Kind::kBool:
    case Value::Kind::kInt:
      r = std::to_chars(buffer, buffer + sizeof buffer, value.integer);
      break;
    case Value::Kind::kUint:
      r = std::to_chars(buffer, buffer + sizeof buffer, value.unsigned_integer);
      break;
    case Value::Kind::kFloat32:
      r = std::to_chars(buffer, buffer + sizeof buffer, static_cast<float>(value.real));
      break;
    case Value::Kind::kFloat64:
      r = std::to_chars(buffer, buffer + sizeof buffer, value.real);
      break;
    case Value::Kind::kEnum:
      if (!enum_numbers && !value.text.empty()) {
        out.append(value.text);
        return;
      }
      r = std::to_chars(buffer, buffer + sizeof buffer, value.integer);
      break;
    case Value::Kind::kChar:
    case Value::Kind::kString:
      out.append(value.text);
      return;
  }
  out.append(buffer, r.ptr);
}

}  // namespace tentacle::cdr
