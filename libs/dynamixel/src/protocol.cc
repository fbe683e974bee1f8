// Protocol 2.0 encoding and the resynchronising decoder.
#include "tentacle/dynamixel/protocol.h"

#include <cstring>

namespace tentacle::dynamixel {
namespace {

constexpr std::uint8_t kHeader[4] = {0xFF, 0xFF, 0xFD, 0x00};

// Table form of the CRC, generated once (poly 0x8005, no reflection).
struct CrcTable {
  std::array<std::uint16_t, 256> table{};
  CrcTable() {
    for (int i = 0; i < 256; ++i) {
      auto c = static_cast<std::uint16_t>(i << 8);
      for (int bit = 0; bit < 8; ++bit) {
        c = static_cast<std::uint16_t>((c & 0x8000) ? ((c << 1) ^ 0x8005) : (c << 1));
      }
      table[static_cast<std::size_t>(i)] = c;
    }
  }
};
const CrcTable kCrc;

}  // namespace

std::uint16_t Crc16(const std::uint8_t* data, std::size_t size, std::uint16_t crc) {
  for (std::size_t i = 0; i < size; ++i) {
    const auto index = static_cast<std::uint8_t>((crc >> 8) ^ data[i]);
    crc = static_cast<std::uint16_t>((crc << 8) ^ kCrc.table[index]);
  }
  return crc;
}

const char* StatusErrorName(std::uint8_t err) {
  switch (static_cast<StatusError>(err & 0x7F)) {
    case StatusError::kNone:
      return "OK";
    case StatusError::kResultFail:
      return "Result Fail";
    case StatusError::kInstructionError:
      return "Instruction Error";
    case StatusError::kCrcError:
      return "CRC Error";
    case StatusError::kDataRangeError:
      return "Data Range Error";
    case StatusError::kDataLengthError:
      return "Data Length Error";
    case StatusError::kDataLimitError:
      return "Data Limit Error";
    case StatusError::kAccessError:
      return "Access Error";
  }
  return "unknown error";
}

std::string DescribeStatus(std::uint8_t err) {
  std::string text = StatusErrorName(err);
  if ((err & kAlertBit) != 0) text += ", hardware alert (read Hardware Error Status)";
  return text;
}

bool EncodePacket(std::uint8_t id, Instruction instruction, const std::uint8_t* params,
                  std::size_t param_count, PacketBuffer& out) {
  auto& b = out.bytes;
  std::memcpy(b.data(), kHeader, 4);
  b[4] = id;
  std::size_t pos = 7;
  // Body = INST + params, stuffed: after every FF FF FD inside the body, an extra FD.
  auto put = [&](std::uint8_t byte) {
    if (pos + 3 > b.size()) return false;  // keep room for the CRC
    b[pos++] = byte;
    if (pos - 7 >= 3 && b[pos - 3] == 0xFF && b[pos - 2] == 0xFF && b[pos - 1] == 0xFD) {
      if (pos + 3 > b.size()) return false;
      b[pos++] = 0xFD;
    }
    return true;
  };
  if (!put(static_cast<std::uint8_t>(instruction))) return false;
  for (std::size_t i = 0; i < param_count; ++i) {
    if (!put(params[i])) return false;
  }
  const std::size_t length = pos - 7 + 2;  // body + CRC
  PutU16(&b[5], static_cast<std::uint16_t>(length));
  const std::uint16_t crc = Crc16(b.data(), pos);
  PutU16(&b[pos], crc);
  out.size = pos + 2;
  return true;
}

bool EncodePing(std::uint8_t id, PacketBuffer& out) {
  return EncodePacket(id, Instruction::kPing, nullptr, 0, out);
}

bool EncodeRead(std::uint8_t id, std::uint16_t address, std::uint16_t length, PacketBuffer& out) {
  std::uint8_t p[4];
  PutU16(p, address);
  PutU16(p + 2, length);
  return EncodePacket(id, Instruction::kRead, p, 4, out);
}

namespace {
bool EncodeAddressData(std::uint8_t id, Instruction instruction, std::uint16_t address,
                       const std::uint8_t* data, std::size_t size, PacketBuffer& out) {
  std::array<std::uint8_t, kMaxParams> p{};
  if (size + 2 > p.size()) return false;
  PutU16(p.data(), address);
  if (size > 0) std::memcpy(p.data() + 2, data, size);
  return EncodePacket(id, instruction, p.data(), size + 2, out);
}

bool EncodeAddressList(Instruction instruction, std::uint16_t address, std::uint16_t length,
                       const std::uint8_t* ids, std::size_t id_count, PacketBuffer& out) {
  std::array<std::uint8_t, kMaxParams> p{};
  if (id_count + 4 > p.size()) return false;
  PutU16(p.data(), address);
  PutU16(p.data() + 2, length);
  std::memcpy(p.data() + 4, ids, id_count);
  return EncodePacket(kBroadcastId, instruction, p.data(), id_count + 4, out);
}
}  // namespace

bool EncodeWrite(std::uint8_t id, std::uint16_t address, const std::uint8_t* data, std::size_t size,
                 PacketBuffer& out) {
  return EncodeAddressData(id, Instruction::kWrite, address, data, size, out);
}

bool EncodeRegWrite(std::uint8_t id, std::uint16_t address, const std::uint8_t* data,
                    std::size_t size, PacketBuffer& out) {
  return EncodeAddressData(id, Instruction::kRegWrite, address, data, size, out);
}

bool EncodeAction(std::uint8_t id, PacketBuffer& out) {
  return EncodePacket(id, Instruction::kAction, nullptr, 0, out);
}

bool EncodeReboot(std::uint8_t id, PacketBuffer& out) {
  return EncodePacket(id, Instruction::kReboot, nullptr, 0, out);
}

bool EncodeFactoryReset(std::uint8_t id, std::uint8_t option, PacketBuffer& out) {
  return EncodePacket(id, Instruction::kFactoryReset, &option, 1, out);
}

bool EncodeClearMultiTurn(std::uint8_t id, PacketBuffer& out) {
  const std::uint8_t p[5] = {0x01, 0x44, 0x58, 0x4C, 0x22};
  return EncodePacket(id, Instruction::kClear, p, 5, out);
}

bool EncodeSyncRead(std::uint16_t address, std::uint16_t length, const std::uint8_t* ids,
                    std::size_t id_count, PacketBuffer& out) {
  return EncodeAddressList(Instruction::kSyncRead, address, length, ids, id_count, out);
}

bool EncodeFastSyncRead(std::uint16_t address, std::uint16_t length, const std::uint8_t* ids,
                        std::size_t id_count, PacketBuffer& out) {
  return EncodeAddressList(Instruction::kFastSyncRead, address, length, ids, id_count, out);
}

bool EncodeSyncWrite(std::uint16_t address, std::uint16_t length, const std::uint8_t* ids,
                     const std::uint8_t* data, std::size_t id_count, PacketBuffer& out) {
  std::array<std::uint8_t, kMaxParams> p{};
  const std::size_t total = 4 + id_count * (1 + static_cast<std::size_t>(length));
  if (total > p.size()) return false;
  PutU16(p.data(), address);
  PutU16(p.data() + 2, length);
  std::size_t pos = 4;
  for (std::size_t i = 0; i < id_count; ++i) {
    p[pos++] = ids[i];
    std::memcpy(p.data() + pos, data + i * length, length);
    pos += length;
  }
  return EncodePacket(kBroadcastId, Instruction::kSyncWrite, p.data(), pos, out);
}

bool EncodeStatus(std::uint8_t id, std::uint8_t err, const std::uint8_t* params,
                  std::size_t param_count, PacketBuffer& out) {
  std::array<std::uint8_t, kMaxParams> p{};
  if (param_count + 1 > p.size()) return false;
  p[0] = err;
  if (param_count > 0) std::memcpy(p.data() + 1, params, param_count);
  return EncodePacket(id, Instruction::kStatus, p.data(), param_count + 1, out);
}

const char* DecodeIssueName(DecodeIssue issue) {
  switch (issue) {
    case DecodeIssue::kNone:
      return "none";
    case DecodeIssue::kGarbage:
      return "garbage before a header";
    case DecodeIssue::kBadCrc:
      return "bad CRC";
    case DecodeIssue::kBadLength:
      return "impossible length field";
    case DecodeIssue::kBadId:
      return "invalid ID (0xFD or 0xFF)";
    case DecodeIssue::kTruncated:
      return "truncated packet";
  }
  return "?";
}

std::size_t FrameBuffer::Feed(const std::uint8_t* data, std::size_t size) {
  const std::size_t room = buffer_.size() - size_;
  const std::size_t taken = size < room ? size : room;
  std::memcpy(buffer_.data() + size_, data, taken);
  size_ += taken;
  return taken;
}

void FrameBuffer::Drop(std::size_t count) {
  if (count >= size_) {
    size_ = 0;
    return;
  }
  std::memmove(buffer_.data(), buffer_.data() + count, size_ - count);
  size_ -= count;
}

std::size_t FrameBuffer::SkipToHeader() {
  std::size_t start = 0;
  for (; start + 4 <= size_; ++start) {
    if (buffer_[start] == 0xFF && buffer_[start + 1] == 0xFF && buffer_[start + 2] == 0xFD &&
        buffer_[start + 3] == 0x00) {
      Drop(start);
      return start;
    }
  }
  // No header: keep what may be its beginning (FF, FF FF or FF FF FD at the end).
  static constexpr std::uint8_t kHeader[3] = {0xFF, 0xFF, 0xFD};
  std::size_t keep = size_ < 3 ? size_ : 3;
  while (keep > 0 && std::memcmp(buffer_.data() + size_ - keep, kHeader, keep) != 0) --keep;
  const std::size_t dropped = size_ - keep;
  Drop(dropped);
  return dropped;
}

bool Decoder::Next(Packet& packet) {
  while (true) {
    const std::size_t garbage = buffer_.SkipToHeader();
    if (garbage > 0) {
      garbage_bytes_ += garbage;
      last_issue_ = DecodeIssue::kGarbage;
    }
    if (buffer_.size() < 7) return false;
    const std::uint8_t id = buffer_[4];
    if (id == 0xFD || id == 0xFF) {
      ++bad_ids_;
      last_issue_ = DecodeIssue::kBadId;
      buffer_.Drop(1);
      continue;
    }
    const std::size_t length = GetU16(buffer_.data() + 5);
    if (length < 3 || 7 + length > kMaxPacketSize) {
      ++length_errors_;
      last_issue_ = DecodeIssue::kBadLength;
      buffer_.Drop(1);
      continue;
    }
    const std::size_t total = 7 + length;
    if (buffer_.size() < total) return false;
    const std::uint16_t expected = GetU16(buffer_.data() + total - 2);
    if (Crc16(buffer_.data(), total - 2) != expected) {
      ++crc_errors_;
      last_issue_ = DecodeIssue::kBadCrc;
      buffer_.Drop(1);  // the frame may have been a false header; rescan from the next byte
      continue;
    }
    // Unstuff the body (INST .. last param).
    const std::uint8_t* body = buffer_.data() + 7;
    const std::size_t body_size = length - 2;
    std::array<std::uint8_t, kMaxPacketSize> plain{};
    std::size_t plain_size = 0;
    for (std::size_t i = 0; i < body_size; ++i) {
      plain[plain_size++] = body[i];
      if (!unstuffed_next_ && plain_size >= 3 && i + 1 < body_size && body[i + 1] == 0xFD &&
          plain[plain_size - 3] == 0xFF && plain[plain_size - 2] == 0xFF &&
          plain[plain_size - 1] == 0xFD) {
        ++i;  // skip the stuffing byte
      }
    }
    unstuffed_next_ = false;
    packet.id = id;
    packet.instruction = plain[0];
    if (packet.is_status()) {
      if (plain_size < 2) {
        ++length_errors_;
        last_issue_ = DecodeIssue::kBadLength;
        buffer_.Drop(total);
        continue;
      }
      packet.error = plain[1];
      packet.param_count = plain_size - 2;
      std::memcpy(packet.params.data(), plain.data() + 2, packet.param_count);
    } else {
      packet.error = 0;
      packet.param_count = plain_size - 1;
      std::memcpy(packet.params.data(), plain.data() + 1, packet.param_count);
    }
    ++packets_;
    buffer_.Drop(total);
    return true;
  }
}

void Decoder::Flush() {
  if (buffer_.size() == 0) return;
  bool header = buffer_.size() >= 2 && buffer_[0] == 0xFF && buffer_[1] == 0xFF;
  if (header) {
    ++truncated_;
    last_issue_ = DecodeIssue::kTruncated;
  } else {
    garbage_bytes_ += buffer_.size();
    last_issue_ = DecodeIssue::kGarbage;
  }
  buffer_.Clear();
  unstuffed_next_ = false;
}

void Decoder::Reset() {
  buffer_.Clear();
  unstuffed_next_ = false;
  last_issue_ = DecodeIssue::kNone;
}

bool ParseFastSyncReadReply(const Packet& packet, std::size_t data_length, FastReplyEntry* entries,
                            std::size_t count) {
  if (!packet.is_status() || packet.id != kBroadcastId || count == 0) return false;
  // Params (after the first ERR): [ID1 data1 CRC1] [ERR2 ID2 data2 CRC2] ... [ERRn IDn datan].
  const std::size_t expected = (1 + data_length) + (count - 1) * (2 + 2 + data_length);
  if (packet.param_count != expected) return false;
  std::size_t pos = 0;
  for (std::size_t k = 0; k < count; ++k) {
    if (k == 0) {
      entries[k].error = packet.error;
    } else {
      pos += 2;  // the previous entry's cumulative CRC
      entries[k].error = packet.params[pos++];
    }
    entries[k].id = packet.params[pos++];
    entries[k].data = &packet.params[pos];
    pos += data_length;
  }
  return true;
}

}  // namespace tentacle::dynamixel
