// The IDL parser: the subset our idl/ uses (every file parses, consts size arrays), name lookup
// through modules, typedefs, inheritance and @value, and errors that name the line and column of
// bad or unsupported IDL and the type that is unknown.
#include <gtest/gtest.h>

#include <string>

#include "tentacle/cdr/idl.h"

namespace tentacle::cdr {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    Schema schema;
    schema.Parse(text, "t.idl");
    return "";
  } catch (const IdlError& e) {
    return e.what();
  }
}

TEST(Idl, ModulesConstsArraysAndEnums) {
  Schema schema;
  schema.Parse(R"(
    #include "header.idl"   // skipped: the text comes resolved
    module a { module b {
      const unsigned short kN = 4;
      const long kM = (kN * 2 + 1) % 5 - -1;  /* 5 */
      enum Color { RED, @value(7) GREEN, BLUE };
      struct Inner { @key octet id; double d; };
      typedef float Pair[2];
      struct Outer {
        Inner inner;
        float v[kN], w[kM][2];
        Pair p;
        Color c;
        string<kN> s;
        sequence<Inner, 3> items;
        sequence<long> any;
        ::a::b::Inner absolute;
      };
    }; };
  )",
               "t.idl");
  std::int64_t n = 0;
  ASSERT_TRUE(schema.IntegerConst("a::b::kM", &n));
  EXPECT_EQ(n, 5);
  const Type& outer = schema.Struct("a/b/Outer");
  EXPECT_EQ(outer.name, "a::b::Outer");
  ASSERT_EQ(outer.fields.size(), 9u);
  EXPECT_EQ(outer.fields[1].type->kind, Type::Kind::kArray);
  EXPECT_EQ(outer.fields[1].type->bound, 4u);
  EXPECT_EQ(outer.fields[2].name, "w");
  EXPECT_EQ(outer.fields[2].type->bound, 5u);
  EXPECT_EQ(outer.fields[2].type->element->bound, 2u);
  EXPECT_EQ(outer.fields[3].type->bound, 2u);
  const Type& color = *outer.fields[4].type;
  ASSERT_EQ(color.enumerators.size(), 3u);
  EXPECT_EQ(color.enumerators[1].value, 7u);
  EXPECT_EQ(color.enumerators[2].value, 8u);
  EXPECT_EQ(outer.fields[5].type->bound, 4u);
  EXPECT_EQ(outer.fields[6].type->kind, Type::Kind::kSequence);
  EXPECT_EQ(outer.fields[6].type->bound, 3u);
  EXPECT_EQ(outer.fields[7].type->bound, 0u);
  EXPECT_EQ(outer.fields[8].type, outer.fields[0].type);
  EXPECT_TRUE(schema.Struct("::a::b::Inner").fields[0].key);
  EXPECT_EQ(schema.StructNames(), (std::vector<std::string>{"a::b::Inner", "a::b::Outer"}));
}

TEST(Idl, InheritanceAndForwardDeclarations) {
  Schema schema;
  schema.Parse(R"(
    struct Later;
    struct Base { long a; };
    struct Derived : Base { long b; };
    struct Later { sequence<Derived> d; };
  )",
               "t.idl");
  const Type& derived = schema.Struct("Derived");
  ASSERT_EQ(derived.fields.size(), 2u);
  EXPECT_EQ(derived.fields[0].name, "a");
  EXPECT_TRUE(schema.Struct("Later").defined);
}

TEST(Idl, ErrorsNameTheLineAndColumn) {
  EXPECT_EQ(ErrorOf("struct A {\n  long x\n};"), "t.idl:3:1: expected ';', found '}'");
  EXPECT_EQ(ErrorOf("struct A { Missing m; };"), "t.idl:1:12: unknown type 'Missing'");
  EXPECT_EQ(ErrorOf("struct A { long a[0]; };"), "t.idl:1:19: array length 0 is not in 1..1048576");
  EXPECT_EQ(ErrorOf("struct A { long a[kX]; };"), "t.idl:1:19: unknown constant 'kX'");
  EXPECT_EQ(ErrorOf("struct A { long a; long a; };"), "t.idl:1:25: member 'a' is declared twice");
  EXPECT_EQ(ErrorOf("struct A { long a; };\nstruct A { long b; };"),
            "t.idl:2:8: 'A' is defined twice");
  EXPECT_EQ(ErrorOf("module m { struct A { long a; };"), "t.idl:1:1: module m is never closed");
  EXPECT_EQ(ErrorOf("/* open"), "t.idl:1:1: comment is never closed");
  EXPECT_EQ(ErrorOf("struct A { long $; };"), "t.idl:1:17: unexpected character '$'");
  EXPECT_EQ(ErrorOf("const long k = 1 / 0;"), "t.idl:1:18: division by zero");
  EXPECT_EQ(ErrorOf("struct A { long 5; };"), "t.idl:1:17: expected a member name, found '5'");
}

TEST(Idl, WhatChangesTheWireFormatIsRefused) {
  EXPECT_EQ(ErrorOf("struct A { @optional long a; };"),
            "t.idl:1:12: @optional changes the wire format and is not supported");
  EXPECT_EQ(ErrorOf("@extensibility(MUTABLE) struct A { long a; };"),
            "t.idl:1:1: @extensibility(MUTABLE) changes the wire format and is not supported");
  EXPECT_EQ(ErrorOf("@bit_bound(8) enum E { X };"),
            "t.idl:1:1: @bit_bound(8) is not supported (enums are 32-bit)");
  EXPECT_EQ(ErrorOf("union U switch (long) { case 1: long a; };"),
            "t.idl:1:1: union is not supported");
  EXPECT_EQ(ErrorOf("struct A { wstring w; };"), "t.idl:1:12: wstring is not supported");
  EXPECT_EQ(ErrorOf("struct A { long double d; };"), "t.idl:1:12: long double is not supported");
  // Harmless annotations are read and ignored.
  EXPECT_EQ(ErrorOf("@final @topic struct A { @id(1) @unit(\"m\") @range(min=0, max=2) long a; };"),
            "");
}

TEST(Idl, UnknownOrIncompleteTypesNameWhatThereIs) {
  Schema schema;
  schema.Parse("module m { struct A { long a; }; struct F; struct B { sequence<F> f; }; };",
               "t.idl");
  try {
    schema.Struct("m::Nope");
    FAIL();
  } catch (const IdlError& e) {
    EXPECT_STREQ(e.what(), "unknown type 'm::Nope' (the IDL defines m::A, m::B)");
  }
  try {
    schema.Struct("m::B");
    FAIL();
  } catch (const IdlError& e) {
    EXPECT_STREQ(e.what(), "struct m::F (used by m::B) is declared but never defined");
  }
  EXPECT_EQ(schema.Find("m::A")->kind, Type::Kind::kStruct);
  EXPECT_EQ(schema.Find("A"), nullptr);
}

}  // namespace
}  // namespace tentacle::cdr
