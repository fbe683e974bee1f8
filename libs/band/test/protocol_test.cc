// The codec: CRC check value, every worked frame of docs/tactor-band.md byte for byte, decoding
// back, range checks of the encoder, and each way the decoder drops a frame and resynchronises.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tentacle/band/protocol.h"

namespace tentacle::band {
namespace {

struct Event {
  Decoder::Result result = Decoder::Result::kNothing;
  Message message{};
  Issue issue = Issue::kNone;
  std::optional<std::uint16_t> issue_seq;
};

// Every non-kNothing result of pushing `bytes`, in order.
std::vector<Event> DecodeAll(Decoder& decoder, std::string_view bytes) {
  std::vector<Event> events;
  for (char c : bytes) {
    Event e;
    e.result = decoder.Push(static_cast<std::uint8_t>(c), e.message);
    if (e.result == Decoder::Result::kNothing) continue;
    if (e.result == Decoder::Result::kIssue) {
      e.issue = decoder.last_issue();
      e.issue_seq = decoder.issue_seq();
    }
    events.push_back(e);
  }
  return events;
}

std::vector<Event> DecodeAll(std::string_view bytes) {
  Decoder decoder;
  return DecodeAll(decoder, bytes);
}

std::string Hex(std::string_view bytes) {
  static const char* kDigits = "0123456789abcdef";
  std::string out;
  for (char c : bytes) {
    const auto b = static_cast<std::uint8_t>(c);
    if (!out.empty()) out += ' ';
    out += kDigits[b >> 4];
    out += kDigits[b & 0xF];
  }
  return out;
}

std::string EncodeText(const Message& m) {
  Frame frame;
  EXPECT_TRUE(Encode(m, frame)) << Describe(m);
  return std::string(frame.text());
}

TEST(BandCrc, CheckValueOfIbm3740) {
  const std::string check = "123456789";
  EXPECT_EQ(Crc16(reinterpret_cast<const std::uint8_t*>(check.data()), check.size()), 0x29B1);
  EXPECT_EQ(Crc16(nullptr, 0), 0xFFFF);  // init, nothing folded in
}

TEST(BandCodec, WorkedSetFrameByteForByte) {
  const std::uint8_t intensity[] = {255, 128, 0};
  Frame frame;
  ASSERT_TRUE(Encode(MakeSet(7, intensity, 3), frame));
  EXPECT_EQ(frame.text(), "$S,7,255,128,0*87BC\r\n");
  EXPECT_EQ(Hex(frame.text()), "24 53 2c 37 2c 32 35 35 2c 31 32 38 2c 30 2a 38 37 42 43 0d 0a");
  // The CRC covers exactly the characters between '$' and '*'.
  const std::string payload = "S,7,255,128,0";
  EXPECT_EQ(Crc16(reinterpret_cast<const std::uint8_t*>(payload.data()), payload.size()), 0x87BC);
}

TEST(BandCodec, WorkedFramesOfEveryType) {
  const std::uint8_t ack[] = {255, 128, 0};
  EXPECT_EQ(EncodeText(MakeHeartbeat(8)), "$H,8*8C40\r\n");
  EXPECT_EQ(EncodeText(MakeAllOff(9)), "$O,9*19F1\r\n");
  EXPECT_EQ(EncodeText(MakeQuery(1)), "$Q,1*C09B\r\n");
  EXPECT_EQ(EncodeText(MakeAck(7, 0, ack, 3)), "$A,7,0,255,128,0*B52F\r\n");
  EXPECT_EQ(EncodeText(MakeInfo(1, 3, 200)), "$I,1,3,200,1*3AAC\r\n");
  EXPECT_EQ(EncodeText(MakeError(Issue::kBadChecksum)), "$E,1*5F38\r\n");
  EXPECT_EQ(EncodeText(MakeError(Issue::kBadValue, 12)), "$E,5,12*E720\r\n");
}

TEST(BandCodec, EveryTypeDecodesBackToTheSameMessage) {
  const std::uint8_t eight[] = {1, 2, 3, 4, 5, 6, 7, 255};
  const std::vector<Message> messages = {MakeSet(0, eight, 1),
                                         MakeSet(65535, eight, 8),
                                         MakeHeartbeat(42),
                                         MakeAllOff(0),
                                         MakeQuery(3),
                                         MakeAck(65535, 65535, eight, 8),
                                         MakeInfo(9, 8, 65535, 7),
                                         MakeError(Issue::kTruncated),
                                         MakeError(Issue::kUnknownType, 65535)};
  for (const Message& m : messages) {
    const auto events = DecodeAll(EncodeText(m));
    ASSERT_EQ(events.size(), 1u) << Describe(m);
    EXPECT_EQ(events[0].result, Decoder::Result::kMessage) << Describe(m);
    EXPECT_TRUE(SameMessage(events[0].message, m))
        << Describe(events[0].message) << " vs " << Describe(m);
  }
  // The longest frame fits the decoder's body with room to spare.
  EXPECT_LE(EncodeText(MakeAck(65535, 65535, eight, 8)).size(), std::size_t{BAND_MAX_BODY} + 2);
}

TEST(BandCodec, EncoderRefusesOutOfRangeMessages) {
  const std::uint8_t nine[9] = {};
  Frame frame;
  EXPECT_FALSE(Encode(MakeSet(1, nine, 0), frame));
  EXPECT_FALSE(Encode(MakeSet(1, nine, 9), frame));
  EXPECT_FALSE(Encode(MakeInfo(1, 0, 200), frame));
  EXPECT_FALSE(Encode(MakeInfo(1, 9, 200), frame));
  EXPECT_FALSE(Encode(MakeInfo(1, 3, 0), frame));
  EXPECT_FALSE(Encode(MakeError(Issue::kNone), frame));
  Message unknown = MakeHeartbeat(1);
  unknown.type = 'Z';
  EXPECT_FALSE(Encode(unknown, frame));
  EXPECT_EQ(frame.size, 0u);
}

TEST(BandCodec, AcceptsWhatATerminalTypes) {
  // Lowercase hex and a bare '\n' (no '\r'), as typed in picocom.
  const auto events = DecodeAll("$S,7,255,128,0*87bc\n");
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].result, Decoder::Result::kMessage);
  // Blank lines between frames are not garbage.
  Decoder decoder;
  EXPECT_TRUE(DecodeAll(decoder, "\r\n\n\r\n").empty());
  EXPECT_EQ(decoder.garbage_bytes(), 0u);
}

TEST(BandResync, GarbageBeforeAFrameIsReportedOnceAndSkipped) {
  Decoder decoder;
  const auto events = DecodeAll(decoder, "noise\x01\xff$H,8*8C40\r\n");
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].issue, Issue::kGarbage);
  EXPECT_EQ(events[1].result, Decoder::Result::kMessage);
  EXPECT_EQ(events[1].message.seq, 8);
  EXPECT_EQ(decoder.garbage_bytes(), 7u);
  EXPECT_EQ(decoder.issues(Issue::kGarbage), 1u);
}

TEST(BandResync, NewStartTruncatesTheOpenFrame) {
  const auto events = DecodeAll("$S,7,25$H,8*8C40\r\n");
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].issue, Issue::kTruncated);
  EXPECT_EQ(events[1].message.type, BAND_HEARTBEAT);
}

TEST(BandResync, FlushDropsAnOpenFrameAsTruncated) {
  Decoder decoder;
  DecodeAll(decoder, "$S,7,25");
  EXPECT_TRUE(decoder.in_frame());
  EXPECT_EQ(decoder.Flush(), Decoder::Result::kIssue);
  EXPECT_EQ(decoder.last_issue(), Issue::kTruncated);
  EXPECT_EQ(decoder.Flush(), Decoder::Result::kNothing);  // nothing open any more
  EXPECT_EQ(DecodeAll(decoder, "$H,8*8C40\r\n").size(), 1u);
}

TEST(BandResync, BadChecksumIsDroppedAndTheNextFrameDecodes) {
  const auto events = DecodeAll("$S,7,255,128,1*87BC\r\n$H,8*8C40\r\n");
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].issue, Issue::kBadChecksum);
  EXPECT_FALSE(events[0].issue_seq.has_value());  // a damaged frame's seq is not trusted
  EXPECT_EQ(events[1].message.type, BAND_HEARTBEAT);
}

TEST(BandResync, OverlongLineIsDroppedUntilItsEnd) {
  const std::string overlong = "$S,1" + std::string(80, '0') + "*0000\r\n";
  const auto events = DecodeAll(overlong + "$H,8*8C40\r\n");
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].issue, Issue::kOverlong);
  EXPECT_EQ(events[1].message.type, BAND_HEARTBEAT);
}

TEST(BandResync, ControlByteInsideAFrameIsMalformed) {
  const auto events =
      DecodeAll(std::string("$H,\x03"
                            "8*8C40\r\n$H,8*8C40\r\n"));
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].issue, Issue::kMalformed);
  EXPECT_EQ(events[1].result, Decoder::Result::kMessage);
}

// Frames with a correct CRC whose text is still not a message.
std::string WithCrc(const std::string& payload) {
  const std::uint16_t crc =
      Crc16(reinterpret_cast<const std::uint8_t*>(payload.data()), payload.size());
  char hex[5];
  std::snprintf(hex, sizeof(hex), "%04X", crc);
  return "$" + payload + "*" + hex + "\r\n";
}

TEST(BandResync, IntactButInvalidFramesSayWhyAndNameTheirSeq) {
  struct Case {
    std::string payload;
    Issue issue;
    std::optional<std::uint16_t> seq;
  };
  const std::vector<Case> cases = {
      {"S,12,256", Issue::kBadValue, 12},                // intensity beyond 255
      {"S,12", Issue::kBadValue, 12},                    // no intensity
      {"S,12,1,1,1,1,1,1,1,1,1", Issue::kBadValue, 12},  // 9 tactors
      {"H,12,5", Issue::kBadValue, 12},                  // extra field
      {"H,70000", Issue::kBadValue, std::nullopt},       // seq beyond 16 bits
      {"Z,12", Issue::kUnknownType, 12},
      {"S,012,5", Issue::kMalformed, std::nullopt},  // leading zero
      {"S,12,,5", Issue::kMalformed, 12},            // empty field
      {"S 12 5", Issue::kMalformed, std::nullopt},
      {"s,12,5", Issue::kMalformed, std::nullopt},  // types are capitals
      {"", Issue::kMalformed, std::nullopt},
  };
  for (const Case& c : cases) {
    const auto events = DecodeAll(WithCrc(c.payload));
    ASSERT_EQ(events.size(), 1u) << c.payload;
    EXPECT_EQ(events[0].issue, c.issue) << c.payload << ": " << IssueName(events[0].issue);
    EXPECT_EQ(events[0].issue_seq, c.seq) << c.payload;
  }
  // A frame without its "*XXXX" tail, or with a short one.
  for (const char* text : {"$H,8\r\n", "$H,8*8C4\r\n", "$H,8*8G40\r\n", "$\r\n"}) {
    const auto events = DecodeAll(text);
    ASSERT_EQ(events.size(), 1u) << text;
    EXPECT_EQ(events[0].issue, Issue::kMalformed) << text;
  }
}

TEST(BandCodec, DescribeNamesTheFields) {
  const std::uint8_t ack[] = {255, 0, 7};
  EXPECT_EQ(Describe(MakeAck(7, 2, ack, 3)), "A seq 7 timeouts 2: 255 0 7");
  EXPECT_EQ(Describe(MakeError(Issue::kBadChecksum)), "E bad checksum");
  EXPECT_EQ(Describe(MakeError(Issue::kBadValue, 3)),
            "E field count or value out of range (seq 3)");
  EXPECT_EQ(Describe(MakeInfo(1, 3, 200)),
            "I seq 1: 3 tactors, heartbeat timeout 200 ms, protocol 1");
}

}  // namespace
}  // namespace tentacle::band
