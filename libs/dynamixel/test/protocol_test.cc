// Protocol 2.0 against every worked packet of ../shared/notes/dynamixel-xm430.md (from the
// e-manual), byte for byte, and the decoder's recovery from garbage, truncation, bad CRCs and
// wrong lengths.
#include <gtest/gtest.h>

#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "tentacle/dynamixel/control_table.h"
#include "tentacle/dynamixel/protocol.h"

namespace tentacle::dynamixel {
namespace {

std::vector<std::uint8_t> Hex(const std::string& text) {
  std::vector<std::uint8_t> bytes;
  std::istringstream in(text);
  std::string item;
  while (in >> item) bytes.push_back(static_cast<std::uint8_t>(std::stoul(item, nullptr, 16)));
  return bytes;
}

std::vector<std::uint8_t> Bytes(const PacketBuffer& b) {
  return std::vector<std::uint8_t>(b.bytes.begin(), b.bytes.begin() + b.size);
}

TEST(Crc16, CheckValue) {
  const std::string check = "123456789";
  EXPECT_EQ(Crc16(reinterpret_cast<const std::uint8_t*>(check.data()), check.size()), 0xFEE8);
}

TEST(Encode, WorkedInstructionPackets) {
  PacketBuffer b;
  ASSERT_TRUE(EncodePing(1, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 01 03 00 01 19 4E"));
  ASSERT_TRUE(EncodePing(kBroadcastId, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 FE 03 00 01 31 42"));
  ASSERT_TRUE(EncodeRead(1, 132, 4, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 01 07 00 02 84 00 04 00 1D 15"));
  std::uint8_t pos512[4];
  PutU32(pos512, 512);
  ASSERT_TRUE(EncodeWrite(1, 116, pos512, 4, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 01 09 00 03 74 00 00 02 00 00 CA 89"));
  std::uint8_t vel200[4];
  PutU32(vel200, 200);
  ASSERT_TRUE(EncodeRegWrite(1, 104, vel200, 4, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 01 09 00 04 68 00 C8 00 00 00 AE 8E"));
  ASSERT_TRUE(EncodeAction(1, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 01 03 00 05 02 CE"));
  ASSERT_TRUE(EncodeReboot(1, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 01 03 00 08 2F 4E"));
  ASSERT_TRUE(EncodeFactoryReset(1, 0x01, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 01 04 00 06 01 A1 E6"));
  ASSERT_TRUE(EncodeClearMultiTurn(1, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 01 08 00 10 01 44 58 4C 22 B1 DC"));
  const std::uint8_t ids12[] = {1, 2};
  ASSERT_TRUE(EncodeSyncRead(132, 4, ids12, 2, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 FE 09 00 82 84 00 04 00 01 02 CE FA"));
  std::uint8_t data[8];
  PutU32(data, 150);
  PutU32(data + 4, 170);
  ASSERT_TRUE(EncodeSyncWrite(116, 4, ids12, data, 2, b));
  EXPECT_EQ(Bytes(b),
            Hex("FF FF FD 00 FE 11 00 83 74 00 04 00 01 96 00 00 00 02 AA 00 00 00 82 87"));
  const std::uint8_t ids374[] = {3, 7, 4};
  ASSERT_TRUE(EncodeFastSyncRead(132, 4, ids374, 3, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 FE 0A 00 8A 84 00 04 00 03 07 04 20 F2"));
  // Bulk Read and Bulk Write through the generic encoder.
  const std::uint8_t bulk_read[] = {0x01, 0x90, 0x00, 0x02, 0x00, 0x02, 0x92, 0x00, 0x01, 0x00};
  ASSERT_TRUE(EncodePacket(kBroadcastId, Instruction::kBulkRead, bulk_read, 10, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 FE 0D 00 92 01 90 00 02 00 02 92 00 01 00 1A 05"));
  const std::uint8_t bulk_write[] = {0x01, 0x20, 0x00, 0x02, 0x00, 0xA0, 0x00,
                                     0x02, 0x1F, 0x00, 0x01, 0x00, 0x50};
  ASSERT_TRUE(EncodePacket(kBroadcastId, Instruction::kBulkWrite, bulk_write, 13, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 FE 10 00 93 01 20 00 02 00 A0 00 02 1F 00 01 00 50 B7 68"));
}

TEST(Encode, WorkedStatusPackets) {
  PacketBuffer b;
  const std::uint8_t ping_reply[] = {0x06, 0x04, 0x26};
  ASSERT_TRUE(EncodeStatus(1, 0, ping_reply, 3, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 01 07 00 55 00 06 04 26 65 5D"));
  ASSERT_TRUE(EncodeStatus(2, 0, ping_reply, 3, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 02 07 00 55 00 06 04 26 6F 6D"));
  std::uint8_t value[4];
  PutU32(value, 166);
  ASSERT_TRUE(EncodeStatus(1, 0, value, 4, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 01 08 00 55 00 A6 00 00 00 8C C0"));
  ASSERT_TRUE(EncodeStatus(1, 0, nullptr, 0, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 01 04 00 55 00 A1 0C"));
  PutU32(value, 2079);
  ASSERT_TRUE(EncodeStatus(2, 0, value, 4, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 02 08 00 55 00 1F 08 00 00 BA BE"));
  const std::uint8_t v119[] = {0x77, 0x00};
  ASSERT_TRUE(EncodeStatus(1, 0, v119, 2, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 01 06 00 55 00 77 00 C3 69"));
  const std::uint8_t v36[] = {0x24};
  ASSERT_TRUE(EncodeStatus(2, 0, v36, 1, b));
  EXPECT_EQ(Bytes(b), Hex("FF FF FD 00 02 05 00 55 00 24 8B A9"));
}

TEST(Decode, WorkedPacketsRoundTrip) {
  Decoder decoder;
  const auto bytes = Hex("FF FF FD 00 01 07 00 55 00 06 04 26 65 5D");
  decoder.Feed(bytes.data(), bytes.size());
  Packet p;
  ASSERT_TRUE(decoder.Next(p));
  EXPECT_TRUE(p.is_status());
  EXPECT_EQ(p.id, 1);
  EXPECT_EQ(p.error, 0);
  ASSERT_EQ(p.param_count, 3u);
  EXPECT_EQ(GetU16(p.params.data()), xm430::kModelNumber);
  EXPECT_EQ(p.params[2], 38);
  EXPECT_FALSE(decoder.Next(p));
  const auto read = Hex("FF FF FD 00 01 07 00 02 84 00 04 00 1D 15");
  decoder.Feed(read.data(), read.size());
  ASSERT_TRUE(decoder.Next(p));
  EXPECT_FALSE(p.is_status());
  EXPECT_EQ(p.instruction, static_cast<std::uint8_t>(Instruction::kRead));
  EXPECT_EQ(GetU16(p.params.data()), 132);
  EXPECT_EQ(GetU16(p.params.data() + 2), 4);
}

TEST(Decode, FastSyncReadReplyWithCumulativeCrcs) {
  Decoder decoder;
  const auto bytes = Hex(
      "FF FF FD 00 FE 19 00 55 00 03 A6 00 00 00 84 08 00 07 1F 08 00 00 16 CA 00 04 FF 03 00 00 "
      "D1 9E");
  decoder.ExpectUnstuffedNext();
  decoder.Feed(bytes.data(), bytes.size());
  Packet p;
  ASSERT_TRUE(decoder.Next(p));
  FastReplyEntry entries[3];
  ASSERT_TRUE(ParseFastSyncReadReply(p, 4, entries, 3));
  EXPECT_EQ(entries[0].id, 3);
  EXPECT_EQ(GetU32(entries[0].data), 166u);
  EXPECT_EQ(entries[1].id, 7);
  EXPECT_EQ(GetU32(entries[1].data), 2079u);
  EXPECT_EQ(entries[2].id, 4);
  EXPECT_EQ(GetU32(entries[2].data), 1023u);
  // The partial CRCs are the CRC of the packet so far.
  const std::size_t first_crc_at = 7 + 1 + 1 + 1 + 4;  // header..INST, ERR, ID, data
  EXPECT_EQ(Crc16(bytes.data(), first_crc_at), GetU16(&bytes[first_crc_at]));
}

TEST(Stuffing, HeaderPatternInParametersIsStuffedAndRestored) {
  PacketBuffer b;
  const std::uint8_t data[] = {0xFF, 0xFF, 0xFD, 0x01, 0xFF, 0xFF, 0xFD};
  ASSERT_TRUE(EncodeWrite(3, 200, data, sizeof(data), b));
  // Two FD inserted; LEN counts them.
  EXPECT_EQ(GetU16(&b.bytes[5]), 3 + 2 + sizeof(data) + 2);
  Decoder decoder;
  decoder.Feed(b.data(), b.size);
  Packet p;
  ASSERT_TRUE(decoder.Next(p));
  ASSERT_EQ(p.param_count, 2 + sizeof(data));
  EXPECT_EQ(std::vector<std::uint8_t>(p.params.begin() + 2, p.params.begin() + p.param_count),
            std::vector<std::uint8_t>(std::begin(data), std::end(data)));
}

TEST(Decoder, ResynchronisesAfterGarbage) {
  Decoder decoder;
  PacketBuffer b;
  EncodePing(1, b);
  const std::uint8_t junk[] = {0x00, 0x13, 0xFF, 0x42, 0xFF, 0xFF, 0x00};
  decoder.Feed(junk, sizeof(junk));
  decoder.Feed(b.data(), b.size);
  Packet p;
  ASSERT_TRUE(decoder.Next(p));
  EXPECT_EQ(p.id, 1);
  EXPECT_EQ(decoder.garbage_bytes(), sizeof(junk));
  EXPECT_EQ(decoder.last_issue(), DecodeIssue::kGarbage);
}

TEST(FrameBuffer, KeepsOnlyATrailingBeginningOfAHeader) {
  // Each case: bytes fed, bytes SkipToHeader keeps.
  const std::vector<std::pair<std::string, std::size_t>> cases = {
      {"00 13 FF", 1},         {"42 FF FF", 2}, {"42 FF FF FD", 3}, {"42 FD", 0},
      {"FF FF FD FD", 0},      {"FF FD FF", 1}, {"FF", 1},          {"", 0},
      {"13 FF FF FD 00 01", 5}};
  for (const auto& [text, kept] : cases) {
    FrameBuffer buffer;
    const auto bytes = Hex(text);
    buffer.Feed(bytes.data(), bytes.size());
    EXPECT_EQ(buffer.SkipToHeader(), bytes.size() - kept) << text;
    ASSERT_EQ(buffer.size(), kept) << text;
    for (std::size_t i = 0; i < kept; ++i) EXPECT_EQ(buffer[i], bytes[bytes.size() - kept + i]);
  }
}

TEST(Decoder, HeaderSplitAfterGarbageAcrossFeeds) {
  Decoder decoder;
  PacketBuffer b;
  EncodePing(3, b);
  const auto first = Hex("AA FF FF FD");  // garbage, then the header's first three bytes
  decoder.Feed(first.data(), first.size());
  Packet p;
  EXPECT_FALSE(decoder.Next(p));
  EXPECT_EQ(decoder.garbage_bytes(), 1u);
  EXPECT_EQ(decoder.buffered(), 3u);
  decoder.Feed(b.data() + 3, b.size - 3);
  ASSERT_TRUE(decoder.Next(p));
  EXPECT_EQ(p.id, 3);
}

TEST(Decoder, DropsBadCrcAndFindsTheNextPacket) {
  Decoder decoder;
  PacketBuffer bad;
  EncodePing(1, bad);
  bad.bytes[bad.size - 1] ^= 0x01;
  PacketBuffer good;
  EncodePing(2, good);
  decoder.Feed(bad.data(), bad.size);
  decoder.Feed(good.data(), good.size);
  Packet p;
  ASSERT_TRUE(decoder.Next(p));
  EXPECT_EQ(p.id, 2);
  EXPECT_EQ(decoder.crc_errors(), 1u);
}

TEST(Decoder, WrongLengthIsCountedAndSkipped) {
  Decoder decoder;
  const auto short_len = Hex("FF FF FD 00 01 02 00 01 00");  // LEN 2 < 3
  decoder.Feed(short_len.data(), short_len.size());
  const auto huge_len = Hex("FF FF FD 00 01 FF 7F 01");  // LEN far beyond any packet
  decoder.Feed(huge_len.data(), huge_len.size());
  PacketBuffer good;
  EncodePing(5, good);
  decoder.Feed(good.data(), good.size);
  Packet p;
  ASSERT_TRUE(decoder.Next(p));
  EXPECT_EQ(p.id, 5);
  EXPECT_EQ(decoder.length_errors(), 2u);
}

TEST(Decoder, TruncatedPacketIsReportedOnFlush) {
  Decoder decoder;
  PacketBuffer b;
  EncodePing(1, b);
  decoder.Feed(b.data(), b.size - 3);
  Packet p;
  EXPECT_FALSE(decoder.Next(p));
  decoder.Flush();
  EXPECT_EQ(decoder.truncated(), 1u);
  EXPECT_EQ(decoder.last_issue(), DecodeIssue::kTruncated);
  decoder.Feed(b.data(), b.size);
  ASSERT_TRUE(decoder.Next(p));
}

TEST(Decoder, SplitFeedsAndBackToBackPackets) {
  std::vector<std::uint8_t> stream;
  for (std::uint8_t id = 1; id <= 20; ++id) {
    PacketBuffer b;
    std::uint8_t v[4];
    PutU32(v, 0xFFFFFD00u + id);  // includes the header pattern
    EncodeStatus(id, 0, v, 4, b);
    stream.insert(stream.end(), b.data(), b.data() + b.size);
  }
  Decoder decoder;
  Packet p;
  std::vector<std::uint8_t> ids;
  for (std::size_t i = 0; i < stream.size(); i += 3) {
    decoder.Feed(&stream[i], std::min<std::size_t>(3, stream.size() - i));
    while (decoder.Next(p)) {
      ids.push_back(p.id);
      EXPECT_EQ(GetU32(p.params.data()), 0xFFFFFD00u + p.id);
    }
  }
  ASSERT_EQ(ids.size(), 20u);
  EXPECT_EQ(decoder.crc_errors() + decoder.length_errors() + decoder.garbage_bytes(), 0u);
}

TEST(Decoder, SurvivesRandomBitFlipsAndNoise) {
  std::mt19937 rng(7);
  Decoder decoder;
  Packet p;
  int good = 0;
  for (int round = 0; round < 2000; ++round) {
    PacketBuffer b;
    std::uint8_t v[4];
    PutU32(v, static_cast<std::uint32_t>(rng()));
    EncodeStatus(static_cast<std::uint8_t>(1 + round % 200), 0, v, 4, b);
    if (round % 3 == 0) b.bytes[rng() % b.size] ^= static_cast<std::uint8_t>(1u << (rng() % 8));
    if (round % 7 == 0) {
      std::uint8_t noise[5];
      for (auto& n : noise) n = static_cast<std::uint8_t>(rng());
      decoder.Feed(noise, sizeof(noise));
    }
    decoder.Feed(b.data(), b.size);
    while (decoder.Next(p)) ++good;
  }
  // Every intact packet is recovered; corrupted ones are dropped, none is made up (a bit flip
  // can only pass the CRC by chance: 1 in 65536).
  EXPECT_GE(good, 2000 - 2000 / 3 - 1);
  EXPECT_LE(good, 2000);
}

TEST(ControlTable, UnitsAndEntries) {
  EXPECT_NEAR(xm430::VelocityRadS(330), 330 * 0.229 * 2 * 3.14159265358979 / 60, 1e-9);
  EXPECT_EQ(xm430::VelocityRaw(xm430::VelocityRadS(-200)), -200);
  EXPECT_NEAR(xm430::CurrentMa(100), 269.0, 1e-9);
  EXPECT_NEAR(xm430::PositionDeg(4096), 360.0, 1e-9);
  EXPECT_EQ(xm430::FindEntry(104), &xm430::kGoalVelocity);
  EXPECT_EQ(xm430::FindEntry(105), nullptr);
  EXPECT_TRUE(xm430::kOperatingMode.eeprom);
  EXPECT_FALSE(xm430::kTorqueEnable.eeprom);
  EXPECT_EQ(xm430::BaudOfCode(3), 1'000'000);
  EXPECT_EQ(xm430::CodeOfBaud(4'000'000), 6);
  EXPECT_EQ(xm430::CodeOfBaud(12345), -1);
  EXPECT_EQ(DescribeStatus(0x87), "Access Error, hardware alert (read Hardware Error Status)");
}

}  // namespace
}  // namespace tentacle::dynamixel
