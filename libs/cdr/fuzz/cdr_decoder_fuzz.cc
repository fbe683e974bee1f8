// libFuzzer entry of the generic CDR decoder and the IDL parser (docs/fuzzing.md). Byte 0 picks
// the mode. Below 0x80: the rest is a payload of one of our topic types (byte 0 picks which),
// decoded with the schema of idl/*.idl. From 0x80: the rest is IDL text up to the first NUL byte
// and a payload after it, decoded as each struct the text defines. Invariants (a broken one
// aborts): only IdlError and DecodeError come out; an error's offset lies inside the payload and
// its message names the type; a decoded row has one cell per column present, each column once,
// in IDL order; decoding the same bytes again gives the same row; every value formats.
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "idl_files.h"
#include "tentacle/cdr/decoder.h"

namespace {

using tentacle::cdr::Cell;
using tentacle::cdr::DecodeError;
using tentacle::cdr::Decoder;
using tentacle::cdr::IdlError;
using tentacle::cdr::Schema;

void Check(bool ok) {
  if (!ok) std::abort();
}

const Schema& TopicSchema() {
  static const Schema* schema = [] {
    auto* s = new Schema;
    s->Parse(tentacle::cdr::testing::ReadIdl("header"), "header.idl");
    for (const auto& name : tentacle::cdr::testing::TopicIdlFiles()) {
      s->Parse(tentacle::cdr::testing::ReadIdl(name), name + ".idl");
    }
    return s;
  }();
  return *schema;
}

void DecodeAndCheck(Decoder& decoder, const std::uint8_t* data, std::size_t size) {
  std::vector<Cell> row, again;
  try {
    decoder.Decode(data, size, row);
  } catch (const DecodeError& e) {
    Check(e.offset() <= size);
    Check(std::string_view(e.what()).find(decoder.type_name()) == 0);
    return;
  }
  const std::vector<std::uint32_t> order = decoder.OrderedColumns();
  std::vector<std::size_t> rank(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) rank[order[i]] = i;
  for (std::size_t i = 0; i < row.size(); ++i) {
    Check(row[i].column < decoder.columns().size());
    if (i > 0) Check(rank[row[i - 1].column] < rank[row[i].column]);
    std::string text;
    tentacle::cdr::AppendText(row[i].value, i % 2 == 0, text);
  }
  decoder.Decode(data, size, again);
  Check(again.size() == row.size());
  for (std::size_t i = 0; i < row.size(); ++i) {
    Check(again[i].column == row[i].column);
    Check(again[i].value.kind == row[i].value.kind);
    Check(again[i].value.integer == row[i].value.integer);
    Check(again[i].value.unsigned_integer == row[i].value.unsigned_integer);
    Check(again[i].value.text == row[i].value.text);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t mode = data[0];
  ++data;
  --size;
  if (mode < 0x80) {
    const Schema& schema = TopicSchema();
    static std::vector<std::unique_ptr<Decoder>> decoders = [&] {
      std::vector<std::unique_ptr<Decoder>> all;
      for (const auto& name : schema.StructNames()) {
        all.push_back(std::make_unique<Decoder>(schema, name));
      }
      return all;
    }();
    DecodeAndCheck(*decoders[mode % decoders.size()], data, size);
    return 0;
  }
  std::size_t split = 0;
  while (split < size && data[split] != 0) ++split;
  const std::string_view text(reinterpret_cast<const char*>(data), split);
  const std::uint8_t* payload = data + (split < size ? split + 1 : split);
  const std::size_t payload_size = size - static_cast<std::size_t>(payload - data);
  Schema schema;
  try {
    schema.Parse(text, "fuzz.idl");
  } catch (const IdlError& e) {
    Check(std::string_view(e.what()).size() > 0);
    return 0;
  }
  std::size_t tried = 0;
  for (const auto& name : schema.StructNames()) {
    if (++tried > 8) break;
    try {
      Decoder decoder(schema, name);
      DecodeAndCheck(decoder, payload, payload_size);
    } catch (const IdlError&) {
      // A struct that is incomplete or too large: refused, as it must be.
    }
  }
  return 0;
}
