// Dynamixel Protocol 2.0 framing: instruction and status packets with CRC-16 (BUYPASS, poly
// 0x8005) and byte stuffing, encoders for every instruction the stack uses, and a streaming
// decoder that resynchronises after garbage, truncated packets, bad CRCs and wrong lengths and
// says which. No allocation: packets live in fixed buffers.
//
// Packet: FF FF FD 00 | ID | LEN_L LEN_H | INST | PARAM... | CRC_L CRC_H, LEN = params + 3
// (after stuffing); a status packet has INST = 0x55 and an ERR byte before its params.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace tentacle::dynamixel {

enum class Instruction : std::uint8_t {
  kPing = 0x01,
  kRead = 0x02,
  kWrite = 0x03,
  kRegWrite = 0x04,
  kAction = 0x05,
  kFactoryReset = 0x06,
  kReboot = 0x08,
  kClear = 0x10,
  kStatus = 0x55,
  kSyncRead = 0x82,
  kSyncWrite = 0x83,
  kFastSyncRead = 0x8A,
  kBulkRead = 0x92,
  kBulkWrite = 0x93,
  kFastBulkRead = 0x9A,
};

/// Error numbers of a status packet's ERR byte (bits 6..0); bit 7 is the hardware alert.
enum class StatusError : std::uint8_t {
  kNone = 0x00,
  kResultFail = 0x01,
  kInstructionError = 0x02,
  kCrcError = 0x03,
  kDataRangeError = 0x04,
  kDataLengthError = 0x05,
  kDataLimitError = 0x06,
  kAccessError = 0x07,
};
constexpr std::uint8_t kAlertBit = 0x80;
constexpr std::uint8_t kBroadcastId = 0xFE;
constexpr std::uint8_t kMaxId = 252;

const char* StatusErrorName(std::uint8_t err);
/// "Access Error" / "Data Range Error, hardware alert" / "OK".
std::string DescribeStatus(std::uint8_t err);

/// CRC-16 of Protocol 2.0 over `data` (check value of "123456789": 0xFEE8).
std::uint16_t Crc16(const std::uint8_t* data, std::size_t size, std::uint16_t crc = 0);

/// Largest packet on the wire we build or accept (a sync read reply set is smaller).
constexpr std::size_t kMaxPacketSize = 1024;
/// Largest parameter block after unstuffing.
constexpr std::size_t kMaxParams = kMaxPacketSize - 10;

/// A buffer holding one encoded packet.
struct PacketBuffer {
  std::array<std::uint8_t, kMaxPacketSize> bytes{};
  std::size_t size = 0;
  const std::uint8_t* data() const { return bytes.data(); }
};

/// Encodes an instruction (or, with Instruction::kStatus, a status packet whose first parameter
/// is the ERR byte) with stuffing and CRC. Returns false when it would not fit.
bool EncodePacket(std::uint8_t id, Instruction instruction, const std::uint8_t* params,
                  std::size_t param_count, PacketBuffer& out);

// Builders of the instructions the driver and the tests use.
bool EncodePing(std::uint8_t id, PacketBuffer& out);
bool EncodeRead(std::uint8_t id, std::uint16_t address, std::uint16_t length, PacketBuffer& out);
bool EncodeWrite(std::uint8_t id, std::uint16_t address, const std::uint8_t* data, std::size_t size,
                 PacketBuffer& out);
bool EncodeRegWrite(std::uint8_t id, std::uint16_t address, const std::uint8_t* data,
                    std::size_t size, PacketBuffer& out);
bool EncodeAction(std::uint8_t id, PacketBuffer& out);
bool EncodeReboot(std::uint8_t id, PacketBuffer& out);
bool EncodeFactoryReset(std::uint8_t id, std::uint8_t option, PacketBuffer& out);
bool EncodeClearMultiTurn(std::uint8_t id, PacketBuffer& out);
bool EncodeSyncRead(std::uint16_t address, std::uint16_t length, const std::uint8_t* ids,
                    std::size_t id_count, PacketBuffer& out);
bool EncodeFastSyncRead(std::uint16_t address, std::uint16_t length, const std::uint8_t* ids,
                        std::size_t id_count, PacketBuffer& out);
/// `data` holds id_count blocks of `length` bytes, in the order of `ids`.
bool EncodeSyncWrite(std::uint16_t address, std::uint16_t length, const std::uint8_t* ids,
                     const std::uint8_t* data, std::size_t id_count, PacketBuffer& out);
/// Status packet from `id` with `err` and `params` (for simulated servos).
bool EncodeStatus(std::uint8_t id, std::uint8_t err, const std::uint8_t* params,
                  std::size_t param_count, PacketBuffer& out);

/// One decoded packet, parameters unstuffed.
struct Packet {
  std::uint8_t id = 0;
  std::uint8_t instruction = 0;
  std::uint8_t error = 0;       ///< status packets only
  std::size_t param_count = 0;  ///< for status packets, the parameters after ERR
  std::array<std::uint8_t, kMaxParams> params{};
  bool is_status() const { return instruction == static_cast<std::uint8_t>(Instruction::kStatus); }
};

/// What the decoder threw away, and why.
enum class DecodeIssue {
  kNone,
  kGarbage,    ///< bytes before a header
  kBadCrc,     ///< a complete frame whose CRC did not match
  kBadLength,  ///< LEN below 3 (instruction) / 4 (status) or beyond the buffer
  kBadId,      ///< ID 0xFD or 0xFF
  kTruncated,  ///< Flush() found an incomplete frame (the line went quiet mid-packet)
};
const char* DecodeIssueName(DecodeIssue issue);

/// The receive buffer both ends of the bus cut frames from: bytes are fed as they arrive and
/// dropped once handled; SkipToHeader() discards what cannot start a frame. Fixed size.
class FrameBuffer {
 public:
  /// Appends bytes; returns how many were taken (the rest must be fed again once frames have
  /// been dropped, if the buffer is full).
  std::size_t Feed(const std::uint8_t* data, std::size_t size);
  void Drop(std::size_t count);
  void Clear() { size_ = 0; }
  /// Drops every byte before the first header FF FF FD 00 (FF FF FD FD is stuffing inside a
  /// packet, not a header); without a header, keeps only a trailing beginning of one. Returns
  /// how many bytes were dropped.
  std::size_t SkipToHeader();
  const std::uint8_t* data() const { return buffer_.data(); }
  std::size_t size() const { return size_; }
  std::uint8_t operator[](std::size_t i) const { return buffer_[i]; }

 private:
  std::array<std::uint8_t, 2 * kMaxPacketSize> buffer_{};
  std::size_t size_ = 0;
};

/// Streaming decoder: feed bytes as they arrive, take complete packets out. Fixed buffer.
class Decoder {
 public:
  /// Appends received bytes (returns how many were taken; the rest must be fed again after
  /// Next() has consumed packets, if the buffer is full).
  std::size_t Feed(const std::uint8_t* data, std::size_t size) { return buffer_.Feed(data, size); }

  /// Extracts the next packet into `packet`; false when no complete packet is buffered.
  /// Frames that fail a check are dropped and counted; the decoder resynchronises on the next
  /// header. `last_issue()` tells what was dropped last.
  bool Next(Packet& packet);

  /// For a Fast Sync Read reply: the next packet is not stuffed (the servo sends it raw).
  void ExpectUnstuffedNext() { unstuffed_next_ = true; }

  /// The line went quiet: an incomplete frame still buffered is dropped as truncated.
  void Flush();
  void Reset();

  DecodeIssue last_issue() const { return last_issue_; }
  std::size_t buffered() const { return buffer_.size(); }
  std::uint64_t packets() const { return packets_; }
  std::uint64_t garbage_bytes() const { return garbage_bytes_; }
  std::uint64_t crc_errors() const { return crc_errors_; }
  std::uint64_t length_errors() const { return length_errors_; }
  std::uint64_t truncated() const { return truncated_; }
  std::uint64_t bad_ids() const { return bad_ids_; }

 private:
  FrameBuffer buffer_;
  bool unstuffed_next_ = false;
  DecodeIssue last_issue_ = DecodeIssue::kNone;
  std::uint64_t packets_ = 0, garbage_bytes_ = 0, crc_errors_ = 0, length_errors_ = 0,
                truncated_ = 0, bad_ids_ = 0;
};

/// One servo's part of a Fast Sync Read reply.
struct FastReplyEntry {
  std::uint8_t error = 0;
  std::uint8_t id = 0;
  const std::uint8_t* data = nullptr;  ///< points into the packet's params
};

/// Splits a decoded Fast Sync Read reply (status from 0xFE) into `count` entries of
/// `data_length` bytes. False when the layout does not match.
bool ParseFastSyncReadReply(const Packet& packet, std::size_t data_length, FastReplyEntry* entries,
                            std::size_t count);

// Little-endian helpers.
inline void PutU16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void PutU32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}
inline std::uint16_t GetU16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::uint32_t GetU32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

}  // namespace tentacle::dynamixel
