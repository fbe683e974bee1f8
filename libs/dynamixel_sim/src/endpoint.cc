// Frame cutting and instruction dispatch of the simulated servos.
#include "tentacle/dynamixel_sim/endpoint.h"

#include <cstring>

namespace tentacle::dynamixel_sim {

using dynamixel::GetU16;
using dynamixel::Instruction;
using dynamixel::kBroadcastId;
using dynamixel::Packet;
using dynamixel::StatusError;

namespace {

std::uint8_t Byte(StatusError error) { return static_cast<std::uint8_t>(error); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// FrameReader

bool FrameReader::Next(Frame& frame, Packet& packet) {
  while (true) {
    garbage_bytes_ += buffer_.SkipToHeader();
    if (buffer_.size() < 7) return false;
    const std::uint8_t id = buffer_[4];
    const std::size_t length = GetU16(buffer_.data() + 5);
    if (id == 0xFD || id == 0xFF || length < 3 || 7 + length > dynamixel::kMaxPacketSize) {
      garbage_bytes_ += 1;
      buffer_.Drop(1);
      continue;
    }
    const std::size_t total = 7 + length;
    if (buffer_.size() < total) return false;
    frame.id = id;
    frame.wire_bytes = total;
    if (dynamixel::Crc16(buffer_.data(), total - 2) != GetU16(buffer_.data() + total - 2)) {
      // The servo has read LEN bytes and drops them all.
      ++bad_crc_frames_;
      frame.kind = Frame::Kind::kBadCrc;
      buffer_.Drop(total);
      return true;
    }
    // The library decoder unstuffs the frame it is given whole.
    decoder_.Reset();
    decoder_.Feed(buffer_.data(), total);
    const bool decoded = decoder_.Next(packet);
    buffer_.Drop(total);
    if (decoded) {
      frame.kind = Frame::Kind::kPacket;
      return true;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Endpoint

Endpoint::Endpoint(Servo* const* servos, std::size_t count)
    : servo_count_(count < kMaxServos ? count : kMaxServos) {
  for (std::size_t i = 0; i < servo_count_; ++i) servos_[i] = servos[i];
}

Servo* Endpoint::Find(std::uint8_t id) {
  for (std::size_t i = 0; i < servo_count_; ++i) {
    if (servos_[i]->id() == id) return servos_[i];
  }
  return nullptr;
}

void Endpoint::AddStatus(const Servo& servo, std::uint8_t id, StatusError error,
                         const std::uint8_t* params, std::size_t count) {
  if (reply_count_ >= replies_.size()) return;
  StatusReply& reply = replies_[reply_count_];
  reply.id = id;
  reply.return_delay_ns = servo.return_delay_ns();
  if (dynamixel::EncodeStatus(id, static_cast<std::uint8_t>(Byte(error) | servo.alert()), params,
                              count, reply.packet)) {
    ++reply_count_;
  }
}

void Endpoint::AddPing(const Servo& servo) {
  std::uint8_t params[3];
  dynamixel::PutU16(params, dynamixel::xm430::kModelNumber);
  params[2] = servo.firmware();
  AddStatus(servo, servo.id(), StatusError::kNone, params, 3);
}

void Endpoint::ReadChain(const std::uint8_t* ids, std::size_t id_count, std::uint16_t address,
                         std::uint16_t length) {
  for (std::size_t k = 0; k < id_count; ++k) {
    Servo* servo = Find(ids[k]);
    // Each servo answers after the one before it; a missing one breaks the chain.
    if (servo == nullptr) return;
    if (servo->status_return_level() < 1) continue;
    const StatusError error = servo->Read(address, length, scratch_.data());
    AddStatus(*servo, servo->id(), error, scratch_.data(),
              error == StatusError::kNone ? length : 0);
  }
}

bool EncodeFastSyncReadReply(const std::uint8_t* errors, const std::uint8_t* ids,
                             const std::uint8_t* data, std::size_t count, std::size_t length,
                             dynamixel::PacketBuffer& out) {
  const std::size_t total = 8 + count * (2 + length + 2);
  if (count == 0 || total > out.bytes.size()) return false;
  auto& b = out.bytes;
  b[0] = 0xFF;
  b[1] = 0xFF;
  b[2] = 0xFD;
  b[3] = 0x00;
  b[4] = kBroadcastId;
  dynamixel::PutU16(&b[5], static_cast<std::uint16_t>(total - 7));
  b[7] = static_cast<std::uint8_t>(Instruction::kStatus);
  std::size_t pos = 8;
  for (std::size_t k = 0; k < count; ++k) {
    b[pos++] = errors[k];
    b[pos++] = ids[k];
    std::memcpy(&b[pos], data + k * length, length);
    pos += length;
    // Cumulative CRC of everything so far; the last one is the packet's CRC.
    dynamixel::PutU16(&b[pos], dynamixel::Crc16(b.data(), pos));
    pos += 2;
  }
  out.size = pos;
  return true;
}

void Endpoint::FastReadChain(const std::uint8_t* ids, std::size_t id_count, std::uint16_t address,
                             std::uint16_t length) {
  std::uint8_t errors[kMaxServos];
  std::uint8_t present[kMaxServos];
  std::size_t count = 0;
  const Servo* first = nullptr;
  if (length * kMaxServos > scratch_.size()) return;
  for (std::size_t k = 0; k < id_count && count < kMaxServos; ++k) {
    Servo* servo = Find(ids[k]);
    if (servo == nullptr) break;
    if (first == nullptr) first = servo;
    std::uint8_t* slot = scratch_.data() + count * length;
    StatusError error = servo->Read(address, length, slot);
    if (error != StatusError::kNone) std::memset(slot, 0, length);
    errors[count] = static_cast<std::uint8_t>(Byte(error) | servo->alert());
    present[count] = servo->id();
    ++count;
  }
  if (count == 0 || first->status_return_level() < 1) return;
  StatusReply& reply = replies_[reply_count_];
  reply.id = kBroadcastId;
  reply.return_delay_ns = first->return_delay_ns();
  if (EncodeFastSyncReadReply(errors, present, scratch_.data(), count, length, reply.packet)) {
    ++reply_count_;
  }
}

void Endpoint::BulkReadChain(const std::uint8_t* params, std::size_t count) {
  for (std::size_t pos = 0; pos + 5 <= count; pos += 5) {
    Servo* servo = Find(params[pos]);
    if (servo == nullptr) return;
    if (servo->status_return_level() < 1) continue;
    const std::uint16_t address = GetU16(params + pos + 1);
    const std::uint16_t length = GetU16(params + pos + 3);
    const StatusError error = servo->Read(address, length, scratch_.data());
    AddStatus(*servo, servo->id(), error, scratch_.data(),
              error == StatusError::kNone ? length : 0);
  }
}

void Endpoint::BulkWrite(const std::uint8_t* params, std::size_t count) {
  for (std::size_t pos = 0; pos + 5 <= count;) {
    const std::uint16_t address = GetU16(params + pos + 1);
    const std::uint16_t length = GetU16(params + pos + 3);
    if (pos + 5 + length > count) return;  // malformed: stop where the blocks stop making sense
    if (Servo* servo = Find(params[pos])) servo->Write(address, params + pos + 5, length);
    pos += 5 + length;
  }
}

std::size_t Endpoint::HandleBadCrc(std::uint8_t id) {
  reply_count_ = 0;
  if (id == kBroadcastId) return 0;
  Servo* servo = Find(id);
  if (servo != nullptr && servo->status_return_level() >= 2) {
    AddStatus(*servo, id, StatusError::kCrcError, nullptr, 0);
  }
  return reply_count_;
}

std::size_t Endpoint::Handle(const Packet& p, std::int64_t now_ns) {
  reply_count_ = 0;
  if (p.is_status()) return 0;  // another device's reply (or an echo): not an instruction
  const bool broadcast = p.id == kBroadcastId;
  for (std::size_t i = 0; i < servo_count_; ++i) {
    if (broadcast || servos_[i]->id() == p.id) servos_[i]->NoteInstruction(now_ns);
  }
  Servo* target = broadcast ? nullptr : Find(p.id);
  if (!broadcast && target == nullptr) return 0;
  const std::uint8_t* params = p.params.data();
  const std::size_t n = p.param_count;

  switch (static_cast<Instruction>(p.instruction)) {
    case Instruction::kPing: {
      if (!broadcast) {
        AddPing(*target);
        break;
      }
      // Every servo answers, lowest ID first.
      std::uint8_t last = 0;
      for (std::size_t k = 0; k < servo_count_; ++k) {
        const Servo* next = nullptr;
        for (std::size_t i = 0; i < servo_count_; ++i) {
          const std::uint8_t id = servos_[i]->id();
          if ((k == 0 || id > last) && (next == nullptr || id < next->id())) next = servos_[i];
        }
        if (next == nullptr) break;
        AddPing(*next);
        last = next->id();
      }
      break;
    }
    case Instruction::kRead: {
      if (broadcast) break;
      StatusError error = StatusError::kDataLengthError;
      std::size_t length = 0;
      if (n == 4) {
        length = GetU16(params + 2);
        error = target->Read(GetU16(params), length, scratch_.data());
      }
      if (target->status_return_level() >= 1) {
        AddStatus(*target, target->id(), error, scratch_.data(),
                  error == StatusError::kNone ? length : 0);
      }
      break;
    }
    case Instruction::kWrite:
    case Instruction::kRegWrite: {
      const bool reg = p.instruction == static_cast<std::uint8_t>(Instruction::kRegWrite);
      auto apply = [&](Servo& servo) {
        if (n < 3) return StatusError::kDataLengthError;
        return reg ? servo.RegWrite(GetU16(params), params + 2, n - 2)
                   : servo.Write(GetU16(params), params + 2, n - 2);
      };
      if (broadcast) {
        for (std::size_t i = 0; i < servo_count_; ++i) apply(*servos_[i]);
        break;
      }
      // The status follows the servo as the instruction found it: a write to ID answers from
      // the old ID, a write to Status Return Level at the old level.
      const std::uint8_t id_before = target->id();
      const std::uint8_t level_before = target->status_return_level();
      const StatusError error = apply(*target);
      if (level_before >= 2) AddStatus(*target, id_before, error, nullptr, 0);
      break;
    }
    case Instruction::kAction: {
      if (broadcast) {
        for (std::size_t i = 0; i < servo_count_; ++i) servos_[i]->Action();
        break;
      }
      const StatusError error = target->Action();
      if (target->status_return_level() >= 2) AddStatus(*target, target->id(), error, nullptr, 0);
      break;
    }
    case Instruction::kFactoryReset: {
      const std::uint8_t option = n >= 1 ? params[0] : 0;
      if (broadcast) {
        if (n != 1 || option == 0xFF) break;  // firmware >= 42 ignores a broadcast reset-all
        for (std::size_t i = 0; i < servo_count_; ++i) {
          if (servos_[i]->CheckFactoryReset(option) == StatusError::kNone) {
            servos_[i]->FactoryReset(option);
          }
        }
        break;
      }
      const StatusError error =
          n != 1 ? StatusError::kDataLengthError : target->CheckFactoryReset(option);
      if (target->status_return_level() >= 2) AddStatus(*target, target->id(), error, nullptr, 0);
      if (error == StatusError::kNone) target->FactoryReset(option);
      break;
    }
    case Instruction::kReboot: {
      if (broadcast) {
        for (std::size_t i = 0; i < servo_count_; ++i) servos_[i]->Reboot();
        break;
      }
      // The status goes out first (with the alert still set), then the servo restarts.
      if (target->status_return_level() >= 2) {
        AddStatus(*target, target->id(), StatusError::kNone, nullptr, 0);
      }
      target->Reboot();
      break;
    }
    case Instruction::kClear: {
      if (broadcast) break;
      StatusError error = StatusError::kDataLengthError;
      if (n == 5) {
        const bool fixed = params[0] == 0x01 && params[1] == 0x44 && params[2] == 0x58 &&
                           params[3] == 0x4C && params[4] == 0x22;
        error = fixed ? target->ClearMultiTurn() : StatusError::kDataRangeError;
      }
      if (target->status_return_level() >= 2) AddStatus(*target, target->id(), error, nullptr, 0);
      break;
    }
    case Instruction::kSyncRead:
    case Instruction::kFastSyncRead: {
      if (!broadcast) {
        if (target->status_return_level() >= 2) {
          AddStatus(*target, target->id(), StatusError::kInstructionError, nullptr, 0);
        }
        break;
      }
      if (n < 5) break;
      const std::uint16_t address = GetU16(params);
      const std::uint16_t length = GetU16(params + 2);
      if (p.instruction == static_cast<std::uint8_t>(Instruction::kSyncRead)) {
        ReadChain(params + 4, n - 4, address, length);
      } else {
        FastReadChain(params + 4, n - 4, address, length);
      }
      break;
    }
    case Instruction::kSyncWrite: {
      if (!broadcast || n < 4) break;
      const std::uint16_t address = GetU16(params);
      const std::size_t length = GetU16(params + 2);
      if (length == 0 || (n - 4) % (1 + length) != 0) break;
      for (std::size_t pos = 4; pos < n; pos += 1 + length) {
        // No status for a sync write: an error here is silent, as on the real bus.
        if (Servo* servo = Find(params[pos])) servo->Write(address, params + pos + 1, length);
      }
      break;
    }
    case Instruction::kBulkRead:
      if (broadcast) BulkReadChain(params, n);
      break;
    case Instruction::kBulkWrite:
      if (broadcast) BulkWrite(params, n);
      break;
    default:
      if (!broadcast && target->status_return_level() >= 2) {
        AddStatus(*target, target->id(), StatusError::kInstructionError, nullptr, 0);
      }
      break;
  }
  return reply_count_;
}

}  // namespace tentacle::dynamixel_sim
