// Bus transactions with timeouts and named errors.
#include "tentacle/dynamixel/bus.h"

#include <cstdio>
#include <cstring>

namespace tentacle::dynamixel {
namespace {

std::string IdText(std::uint8_t id) { return "ID " + std::to_string(id); }

}  // namespace

Bus::Bus(serial::SerialPort port, std::chrono::microseconds reply_timeout)
    : port_(std::move(port)), reply_timeout_(reply_timeout) {}

void Bus::Send(const PacketBuffer& packet) {
  ++stats_.transactions;
  // Anything still buffered, in the decoder or unread in the port, belongs to an earlier,
  // failed transaction: a late reply must not be taken as this one's.
  decoder_.Flush();
  port_.Flush();
  try {
    port_.Write(packet.data(), packet.size);
  } catch (const serial::SerialError& error) {
    throw BusError(BusError::Kind::kSerial, packet.bytes[4], error.what());
  }
}

void Bus::Receive(std::uint8_t id, const char* what, Packet& packet, std::size_t params) {
  const auto deadline = std::chrono::steady_clock::now() + reply_timeout_;
  std::uint8_t chunk[256];
  std::size_t stale_params = kAnyParams;
  while (true) {
    while (decoder_.Next(packet)) {
      // A status from another ID (or an echo on a half-duplex adapter): not ours, skip it.
      if (!packet.is_status() || packet.id != id) continue;
      if (params == kAnyParams || (packet.error & 0x7F) != 0 || packet.param_count == params) {
        return;
      }
      // The right servo, the wrong answer: its late reply to an instruction that timed out
      // (the flush before sending cannot catch a reply still on its way). Ours may follow.
      ++stats_.stale_replies;
      stale_params = packet.param_count;
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) {
      ++stats_.timeouts;
      const bool partial = decoder_.buffered() > 0;
      decoder_.Flush();
      stats_.crc_errors = decoder_.crc_errors();
      stats_.garbage_bytes = decoder_.garbage_bytes();
      throw BusError(BusError::Kind::kTimeout, id,
                     IdText(id) + ": no reply to " + what + " within " +
                         std::to_string(reply_timeout_.count()) + " us" +
                         (partial ? " (truncated packet)"
                          : stale_params != kAnyParams
                              ? " (a reply with " + std::to_string(stale_params) +
                                    " parameters skipped, expected " + std::to_string(params) + ")"
                          : decoder_.crc_errors() > 0 ? " (bad CRC seen)"
                                                      : ""));
    }
    std::size_t n = 0;
    try {
      n = port_.Read(chunk, sizeof(chunk),
                     std::chrono::duration_cast<std::chrono::microseconds>(deadline - now));
    } catch (const serial::SerialError& error) {
      throw BusError(BusError::Kind::kSerial, id, error.what());
    }
    decoder_.Feed(chunk, n);
  }
}

void Bus::CheckStatus(const Packet& packet, const char* what) {
  if ((packet.error & 0x7F) != 0) {
    ++stats_.status_errors;
    throw BusError(BusError::Kind::kStatus, packet.id,
                   IdText(packet.id) + ": " + what + " failed: " + DescribeStatus(packet.error));
  }
}

std::uint16_t Bus::Ping(std::uint8_t id, std::uint8_t* firmware) {
  EncodePing(id, out_);
  Send(out_);
  Receive(id, "Ping", in_, 3);
  CheckStatus(in_, "Ping");
  if (firmware != nullptr) *firmware = in_.params[2];
  return GetU16(in_.params.data());
}

void Bus::Read(std::uint8_t id, std::uint16_t address, std::uint16_t length, std::uint8_t* out) {
  EncodeRead(id, address, length, out_);
  Send(out_);
  Receive(id, "Read", in_, length);
  CheckStatus(in_, "Read");
  std::memcpy(out, in_.params.data(), length);
}

void Bus::Write(std::uint8_t id, std::uint16_t address, const std::uint8_t* data,
                std::size_t size) {
  EncodeWrite(id, address, data, size, out_);
  Send(out_);
  if (id == kBroadcastId) return;  // broadcast writes are not answered
  char what[48];
  std::snprintf(what, sizeof(what), "Write at address %u", static_cast<unsigned>(address));
  Receive(id, what, in_, 0);
  CheckStatus(in_, what);
}

void Bus::Write1(std::uint8_t id, std::uint16_t address, std::uint8_t value) {
  Write(id, address, &value, 1);
}

void Bus::Write4(std::uint8_t id, std::uint16_t address, std::int32_t value) {
  std::uint8_t data[4];
  PutU32(data, static_cast<std::uint32_t>(value));
  Write(id, address, data, 4);
}

void Bus::Reboot(std::uint8_t id) {
  EncodeReboot(id, out_);
  Send(out_);
  Receive(id, "Reboot", in_, 0);
  CheckStatus(in_, "Reboot");
}

void Bus::SyncWrite(std::uint16_t address, std::uint16_t length, const std::uint8_t* ids,
                    const std::uint8_t* data, std::size_t count) {
  if (!EncodeSyncWrite(address, length, ids, data, count, out_)) {
    throw BusError(BusError::Kind::kProtocol, kBroadcastId, "Sync Write too large");
  }
  Send(out_);
}

void Bus::SyncRead(std::uint16_t address, std::uint16_t length, const std::uint8_t* ids,
                   std::size_t count, std::uint8_t* out, std::uint8_t* errors) {
  EncodeSyncRead(address, length, ids, count, out_);
  Send(out_);
  for (std::size_t i = 0; i < count; ++i) {
    Receive(ids[i], "Sync Read", in_, length);
    errors[i] = in_.error;
    if ((in_.error & 0x7F) == 0) std::memcpy(out + i * length, in_.params.data(), length);
  }
}

void Bus::FastSyncRead(std::uint16_t address, std::uint16_t length, const std::uint8_t* ids,
                       std::size_t count, std::uint8_t* out, std::uint8_t* errors) {
  EncodeFastSyncRead(address, length, ids, count, out_);
  Send(out_);
  decoder_.ExpectUnstuffedNext();
  Receive(kBroadcastId, "Fast Sync Read", in_, kAnyParams);
  FastReplyEntry entries[32];
  if (count > 32 || !ParseFastSyncReadReply(in_, length, entries, count)) {
    throw BusError(BusError::Kind::kProtocol, kBroadcastId, "Fast Sync Read reply malformed");
  }
  for (std::size_t i = 0; i < count; ++i) {
    if (entries[i].id != ids[i]) {
      throw BusError(BusError::Kind::kProtocol, ids[i],
                     IdText(ids[i]) + ": Fast Sync Read reply out of order");
    }
    errors[i] = entries[i].error;
    std::memcpy(out + i * length, entries[i].data, length);
  }
}

}  // namespace tentacle::dynamixel
