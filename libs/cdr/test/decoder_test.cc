// The decoder on payloads built byte by byte: XCDR1 alignment (8-byte values to 8, counted from
// the end of the encapsulation header) in both byte orders, XCDR2's 4-byte cap, the checks on
// strings, booleans, bounds and trailing bytes, and the text of every kind of value.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "tentacle/cdr/decoder.h"

namespace tentacle::cdr {
namespace {

constexpr const char* kIdl = R"(
  module t {
    enum E { E_A, E_B };
    struct S {
      octet o;
      double d;
      short s;
      string<4> name;
      boolean b;
      sequence<E, 2> es;
      char c;
      long long t_time_ns;
    };
  };
)";

// Little-endian byte builder with XCDR1 alignment relative to byte 4.
class Bytes {
 public:
  explicit Bytes(std::uint8_t kind = 0x01) : b_{0x00, kind, 0x00, 0x00} {}
  Bytes& Align(std::size_t n) {
    while ((b_.size() - 4) % n != 0) b_.push_back(0xEE);
    return *this;
  }
  Bytes& U(std::uint64_t v, std::size_t n, bool big = false) {
    Align(n);
    for (std::size_t i = 0; i < n; ++i) {
      b_.push_back(static_cast<std::uint8_t>(v >> ((big ? n - 1 - i : i) * 8)));
    }
    return *this;
  }
  Bytes& Raw(const std::string& s) {
    b_.insert(b_.end(), s.begin(), s.end());
    return *this;
  }
  std::vector<std::uint8_t> b_;
};

std::uint64_t Bits(double d) {
  std::uint64_t u;
  std::memcpy(&u, &d, sizeof u);
  return u;
}

std::vector<std::uint8_t> Sample(bool big = false) {
  Bytes x(big ? 0x00 : 0x01);
  x.U(200, 1, big).U(Bits(-2.5), 8, big).U(0xFFFE, 2, big);
  x.U(4, 4, big).Raw(std::string("abc\0", 4));
  x.U(1, 1, big).U(2, 4, big).U(1, 4, big).U(5, 4, big).Raw("Z");
  x.U(static_cast<std::uint64_t>(-1234567890123LL), 8, big);
  return x.b_;
}

std::map<std::string, std::string> Texts(Decoder& decoder, const std::vector<std::uint8_t>& p,
                                         bool enum_numbers = false) {
  std::vector<Cell> row;
  decoder.Decode(p.data(), p.size(), row);
  std::map<std::string, std::string> out;
  for (const Cell& cell : row) {
    std::string text;
    AppendText(cell.value, enum_numbers, text);
    out[decoder.columns()[cell.column].name] = text;
  }
  return out;
}

std::string ErrorOf(Decoder& decoder, const std::vector<std::uint8_t>& p) {
  std::vector<Cell> row;
  try {
    decoder.Decode(p.data(), p.size(), row);
    return "";
  } catch (const DecodeError& e) {
    return e.what();
  }
}

class DecoderTest : public ::testing::Test {
 protected:
  DecoderTest() { schema_.Parse(kIdl, "t.idl"); }
  Schema schema_;
};

TEST_F(DecoderTest, AlignsAsXcdr1InBothByteOrders) {
  Decoder decoder(schema_, "t::S");
  const std::map<std::string, std::string> expected = {
      {"o", "200"},     {"d", "-2.5"},
      {"s", "-2"},      {"name", "abc"},
      {"b", "1"},       {"es.length", "2"},
      {"es[0]", "E_B"}, {"es[1]", "5"},
      {"c", "Z"},       {"t_time_ns", "-1234567890123"}};
  EXPECT_EQ(Texts(decoder, Sample(false)), expected);
  EXPECT_EQ(Texts(decoder, Sample(true)), expected);
  auto numbers = Texts(decoder, Sample(false), true);
  EXPECT_EQ(numbers["es[0]"], "1");
  EXPECT_EQ(Sample(false)[5], 0xEE);  // the double sits at offset 12, aligned to 8 after byte 4
  for (const Column& c : decoder.columns()) EXPECT_EQ(c.time_ns, c.name == "t_time_ns") << c.name;
}

TEST_F(DecoderTest, Xcdr2CapsAlignmentAtFour) {
  Schema schema;
  schema.Parse("struct P { octet o; double d; };", "p.idl");
  Decoder decoder(schema, "P");
  Bytes x(0x07);
  x.U(9, 1).Align(4).U(Bits(0.25) & 0xFFFFFFFF, 4).U(Bits(0.25) >> 32, 4);
  EXPECT_EQ(Texts(decoder, x.b_)["d"], "0.25");
  Bytes y(0x01);
  y.U(9, 1).U(Bits(0.25), 8);
  EXPECT_EQ(y.b_.size(), 4u + 16u);
  EXPECT_EQ(Texts(decoder, y.b_)["d"], "0.25");
}

TEST_F(DecoderTest, BadPayloadsNameTheTypeFieldAndOffset) {
  Decoder decoder(schema_, "t::S");
  auto p = Sample();
  EXPECT_EQ(ErrorOf(decoder, {0x00}),
            "t::S: offset 0: payload of 1 bytes is shorter than its 4-byte encapsulation header");
  auto pl = p;
  pl[1] = 0x03;
  EXPECT_EQ(ErrorOf(decoder, pl),
            "t::S: offset 0: encapsulation 0x0003 (PL_CDR_LE) is not supported (only CDR_LE/BE "
            "and PLAIN_CDR2_LE/BE)");
  auto no_nul = p;
  no_nul[31] = 'x';  // the string's terminator (length at 24, chars 28..31)
  EXPECT_EQ(ErrorOf(decoder, no_nul), "t::S: name: offset 24: string is not NUL-terminated");
  auto long_name = Bytes().U(1, 1).U(0, 8).U(0, 2).U(6, 4).Raw(std::string("abcde\0", 6)).b_;
  EXPECT_EQ(ErrorOf(decoder, long_name),
            "t::S: name: offset 24: string of 5 characters exceeds its bound 4");
  auto bad_bool = p;
  bad_bool[32] = 2;
  EXPECT_EQ(ErrorOf(decoder, bad_bool), "t::S: b: offset 32: boolean byte 2 is neither 0 nor 1");
  auto long_seq = p;
  long_seq[36] = 3;
  EXPECT_EQ(ErrorOf(decoder, long_seq),
            "t::S: es.length: offset 36: sequence of 3 elements exceeds its bound 2");
  auto tail = p;
  tail.insert(tail.end(), {0, 0, 0});
  EXPECT_EQ(ErrorOf(decoder, tail), "");  // RTPS padding
  tail.push_back(0);
  EXPECT_EQ(ErrorOf(decoder, tail),
            "t::S: offset 60: 4 bytes follow the last field (the schema does not describe this "
            "payload)");
  auto cut = p;
  cut.resize(50);
  EXPECT_EQ(ErrorOf(decoder, cut),
            "t::S: t_time_ns: offset 49: truncated: needs 11 bytes, 1 remain");
}

TEST_F(DecoderTest, AHugeSequenceLengthIsRefusedBeforeLayingOutColumns) {
  Schema schema;
  schema.Parse("struct Q { sequence<double> v; };", "q.idl");
  Decoder decoder(schema, "Q");
  const auto p = Bytes().U(0xFFFFFFFF, 4).U(0, 8).b_;
  EXPECT_EQ(ErrorOf(decoder, p),
            "Q: v.length: offset 4: truncated: a sequence of 4294967295 elements needs at least "
            "34359738360 bytes, 12 remain");
  EXPECT_EQ(decoder.columns().size(), 1u);
  const auto ok = Bytes().U(2, 4).U(Bits(1.5), 8).U(Bits(-0.0), 8).b_;
  EXPECT_EQ(Texts(decoder, ok), (std::map<std::string, std::string>{
                                    {"v.length", "2"}, {"v[0]", "1.5"}, {"v[1]", "-0"}}));
  EXPECT_EQ(decoder.columns().size(), 3u);
}

TEST_F(DecoderTest, TooManyColumnsIsAnError) {
  Schema schema;
  schema.Parse("struct W { float a[300][300]; };", "w.idl");
  try {
    Decoder decoder(schema, "W");
    FAIL();
  } catch (const IdlError& e) {
    EXPECT_STREQ(e.what(), "struct W has more than 65536 columns");
  }
  EXPECT_THROW(Decoder(schema_, "t::E"), IdlError);  // an enum is no sample type
}

TEST(AppendText, ShortestRoundTrip) {
  auto text = [](Value v) {
    std::string s;
    AppendText(v, false, s);
    return s;
  };
  Value f;
  f.kind = Value::Kind::kFloat32;
  f.real = static_cast<double>(0.1f);
  EXPECT_EQ(text(f), "0.1");
  f.kind = Value::Kind::kFloat64;
  EXPECT_EQ(text(f), "0.10000000149011612");
  f.real = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(text(f), "nan");
  Value u;
  u.kind = Value::Kind::kUint;
  u.unsigned_integer = std::numeric_limits<std::uint64_t>::max();
  EXPECT_EQ(text(u), "18446744073709551615");
  Value e;
  e.kind = Value::Kind::kEnum;
  e.integer = 3;
  e.text = "THREE";
  EXPECT_EQ(text(e), "THREE");
  std::string numbers;
  AppendText(e, true, numbers);
  EXPECT_EQ(numbers, "3");
}

}  // namespace
}  // namespace tentacle::cdr
