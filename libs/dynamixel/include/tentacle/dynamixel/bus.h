// A Protocol 2.0 bus over a serial port: one transaction at a time (instruction out, the
// expected status packets in, with a timeout), and the typed operations the actuation needs.
// Errors name the servo, the instruction and what went wrong (timeout, status error, decoder
// issue); nothing here allocates per transaction.
#pragma once

#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "tentacle/dynamixel/protocol.h"
#include "tentacle/serial/serial_port.h"

namespace tentacle::dynamixel {

class BusError : public std::runtime_error {
 public:
  enum class Kind { kTimeout, kStatus, kProtocol, kSerial };
  BusError(Kind kind, std::uint8_t id, const std::string& what)
      : std::runtime_error(what), kind_(kind), id_(id) {}
  Kind kind() const { return kind_; }
  std::uint8_t id() const { return id_; }

 private:
  Kind kind_;
  std::uint8_t id_;
};

struct BusStats {
  std::uint64_t transactions = 0;
  std::uint64_t timeouts = 0;
  std::uint64_t status_errors = 0;
  std::uint64_t crc_errors = 0;
  std::uint64_t garbage_bytes = 0;
  /// Status packets from the right ID with the wrong parameter count, skipped: late replies to
  /// an earlier, timed-out instruction.
  std::uint64_t stale_replies = 0;
};

class Bus {
 public:
  /// `reply_timeout`: how long to wait for each status packet after the instruction was sent
  /// (covers the servo's Return Delay Time plus the packet on the wire).
  Bus(serial::SerialPort port, std::chrono::microseconds reply_timeout);

  serial::SerialPort& port() { return port_; }
  const BusStats& stats() const { return stats_; }
  void set_reply_timeout(std::chrono::microseconds timeout) { reply_timeout_ = timeout; }

  /// Ping: returns the model number; `firmware` receives the firmware version when not null.
  std::uint16_t Ping(std::uint8_t id, std::uint8_t* firmware = nullptr);
  void Read(std::uint8_t id, std::uint16_t address, std::uint16_t length, std::uint8_t* out);
  void Write(std::uint8_t id, std::uint16_t address, const std::uint8_t* data, std::size_t size);
  void Write1(std::uint8_t id, std::uint16_t address, std::uint8_t value);
  void Write4(std::uint8_t id, std::uint16_t address, std::int32_t value);
  void Reboot(std::uint8_t id);
  /// No status is returned for a sync write.
  void SyncWrite(std::uint16_t address, std::uint16_t length, const std::uint8_t* ids,
                 const std::uint8_t* data, std::size_t count);
  /// Reads `length` bytes at `address` from each ID into out[i * length]; `errors[i]` gets each
  /// servo's ERR byte (the alert bit included). Throws on a timeout or a broken reply.
  void SyncRead(std::uint16_t address, std::uint16_t length, const std::uint8_t* ids,
                std::size_t count, std::uint8_t* out, std::uint8_t* errors);
  /// The same with one reply packet (Fast Sync Read, firmware >= 45).
  void FastSyncRead(std::uint16_t address, std::uint16_t length, const std::uint8_t* ids,
                    std::size_t count, std::uint8_t* out, std::uint8_t* errors);

 private:
  void Send(const PacketBuffer& packet);
  static constexpr std::size_t kAnyParams = static_cast<std::size_t>(-1);
  /// Waits for the next status packet from `id` that answers this instruction: one reporting an
  /// error, or one with `params` parameters (kAnyParams: any). Throws BusError on timeout.
  void Receive(std::uint8_t id, const char* what, Packet& packet, std::size_t params);
  void CheckStatus(const Packet& packet, const char* what);

  serial::SerialPort port_;
  std::chrono::microseconds reply_timeout_;
  Decoder decoder_;
  PacketBuffer out_;
  Packet in_;
  BusStats stats_;
};

}  // namespace tentacle::dynamixel
