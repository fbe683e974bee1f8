// The servos' side of a Protocol 2.0 bus: FrameReader cuts the received byte stream into frames
// the way a servo does (header, ID, LEN, then LEN bytes; a frame whose CRC fails is reported with
// its ID so the addressed servo can answer CRC Error), and Endpoint takes each decoded
// instruction packet and produces the status packets the simulated servos send, in wire order,
// each with the Return Delay Time of its sender. Who answers follows the protocol: only the
// addressed ID, nothing for broadcast Read/Write/Sync Write, one packet per servo in ID order
// for Sync Read and broadcast Ping, one combined packet for Fast Sync Read; Status Return Level
// 0 answers Ping only, 1 Ping and reads, 2 everything. Fixed buffers, no allocation.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "tentacle/dynamixel/protocol.h"
#include "tentacle/dynamixel_sim/servo.h"

namespace tentacle::dynamixel_sim {

/// One frame cut from the stream.
struct Frame {
  enum class Kind { kPacket, kBadCrc };
  Kind kind = Kind::kPacket;
  std::uint8_t id = 0;         ///< the ID field as received
  std::size_t wire_bytes = 0;  ///< bytes of the frame on the wire (stuffed)
};

class FrameReader {
 public:
  /// Appends received bytes; returns how many were taken (call Next() and feed the rest).
  std::size_t Feed(const std::uint8_t* data, std::size_t size) { return buffer_.Feed(data, size); }
  /// The next complete frame; for Kind::kPacket `packet` holds the decoded instruction.
  bool Next(Frame& frame, dynamixel::Packet& packet);
  std::uint64_t garbage_bytes() const { return garbage_bytes_; }
  std::uint64_t bad_crc_frames() const { return bad_crc_frames_; }

 private:
  dynamixel::FrameBuffer buffer_;
  dynamixel::Decoder decoder_;
  std::uint64_t garbage_bytes_ = 0;
  std::uint64_t bad_crc_frames_ = 0;
};

/// One status packet to send.
struct StatusReply {
  std::uint8_t id = 0;               ///< sender (0xFE for a Fast Sync Read reply)
  std::int64_t return_delay_ns = 0;  ///< the sender's Return Delay Time before it starts
  dynamixel::PacketBuffer packet;
};

class Endpoint {
 public:
  static constexpr std::size_t kMaxServos = 8;

  /// The servos on the bus (not owned; at most kMaxServos).
  Endpoint(Servo* const* servos, std::size_t count);

  /// Processes one instruction packet received at `now_ns`; returns how many status packets the
  /// servos send (reply(0) first on the wire).
  std::size_t Handle(const dynamixel::Packet& instruction, std::int64_t now_ns);
  /// A frame with a bad CRC whose ID field was `id`: that servo answers CRC Error (at Status
  /// Return Level 2); broadcast or unknown IDs get no answer.
  std::size_t HandleBadCrc(std::uint8_t id);

  const StatusReply& reply(std::size_t index) const { return replies_[index]; }
  std::size_t reply_count() const { return reply_count_; }

 private:
  Servo* Find(std::uint8_t id);
  void AddStatus(const Servo& servo, std::uint8_t id, dynamixel::StatusError error,
                 const std::uint8_t* params, std::size_t count);
  void AddPing(const Servo& servo);
  void ReadChain(const std::uint8_t* ids, std::size_t id_count, std::uint16_t address,
                 std::uint16_t length);
  void FastReadChain(const std::uint8_t* ids, std::size_t id_count, std::uint16_t address,
                     std::uint16_t length);
  void BulkReadChain(const std::uint8_t* params, std::size_t count);
  void BulkWrite(const std::uint8_t* params, std::size_t count);

  std::array<Servo*, kMaxServos> servos_{};
  std::size_t servo_count_ = 0;
  std::array<StatusReply, kMaxServos> replies_{};
  std::size_t reply_count_ = 0;
  std::array<std::uint8_t, dynamixel::kMaxParams> scratch_{};
};

/// Builds a Fast Sync Read reply (ID 0xFE, no stuffing, each servo's part closed by the
/// cumulative CRC of the packet so far) from `count` parts of `length` bytes in `data`.
bool EncodeFastSyncReadReply(const std::uint8_t* errors, const std::uint8_t* ids,
                             const std::uint8_t* data, std::size_t count, std::size_t length,
                             dynamixel::PacketBuffer& out);

}  // namespace tentacle::dynamixel_sim
