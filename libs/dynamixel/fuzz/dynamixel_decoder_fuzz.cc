// libFuzzer entry for tentacle::dynamixel::Decoder and ParseFastSyncReadReply: arbitrary bytes
// fed in arbitrary chunk sizes, every packet taken out and parsed as a Fast Sync Read reply of
// every layout that could fit. Invariants: Feed always makes progress; buffered() stays within
// the buffer; param_count <= kMaxParams (one less for a status packet) and the ID is never 0xFD
// or 0xFF; the packets do not depend on how the bytes were chunked; a packet re-encoded with
// stuffing decodes back to itself; a Fast Sync Read parse succeeds exactly for the layout the
// length allows, and then every entry points inside the packet's parameters and nothing beyond
// `count` entries is written. A broken invariant aborts (a crash to libFuzzer, a failed test to
// the replay test). ASan and UBSan, on in the fuzz build, watch every access in between.
//
// Input: byte 0 chooses which packets are expected unstuffed (bit i: packet i % 7; bit 7 off:
// none), byte 1 seeds the chunk sizes; the rest is the line.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "tentacle/dynamixel/protocol.h"

namespace {

namespace dxl = tentacle::dynamixel;

void Require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "dynamixel fuzz invariant broken: %s\n", what);
  std::abort();
}

bool SamePacket(const dxl::Packet& a, const dxl::Packet& b) {
  return a.id == b.id && a.instruction == b.instruction && a.error == b.error &&
         a.param_count == b.param_count &&
         std::memcmp(a.params.data(), b.params.data(), a.param_count) == 0;
}

// Decodes `data` fed in chunks from `next_chunk` (returns 1..N), with ExpectUnstuffedNext()
// armed once for every packet index whose bit is set in `unstuffed_mask`.
template <typename ChunkFn>
std::vector<dxl::Packet> DecodeAll(const std::uint8_t* data, std::size_t size,
                                   std::uint8_t unstuffed_mask, ChunkFn next_chunk) {
  static dxl::Decoder decoder;  // ~2 KB of buffer: not on the stack of every call
  decoder = dxl::Decoder();
  std::vector<dxl::Packet> packets;
  std::size_t armed_for = SIZE_MAX;
  auto drain = [&] {
    while (true) {
      const std::size_t index = packets.size();
      if ((unstuffed_mask & 0x80) != 0 && ((unstuffed_mask >> (index % 7)) & 1) != 0 &&
          armed_for != index) {
        decoder.ExpectUnstuffedNext();
        armed_for = index;
      }
      static dxl::Packet packet;
      if (!decoder.Next(packet)) break;
      Require(packet.param_count <= dxl::kMaxParams, "param_count <= kMaxParams");
      Require(!packet.is_status() || packet.param_count + 1 <= dxl::kMaxParams,
              "status params and ERR fit");
      Require(packet.id != 0xFD && packet.id != 0xFF, "decoded ID is valid");
      packets.push_back(packet);
      Require(decoder.packets() == packets.size(), "packets() counts every packet");
    }
    Require(decoder.buffered() <= 2 * dxl::kMaxPacketSize, "buffered within the buffer");
  };
  std::size_t pos = 0;
  while (pos < size) {
    std::size_t chunk = next_chunk();
    if (chunk > size - pos) chunk = size - pos;
    std::size_t fed = 0;
    while (fed < chunk) {
      const std::size_t taken = decoder.Feed(data + pos + fed, chunk - fed);
      fed += taken;
      drain();
      // Once Next() has taken what it can, the buffer must have room again, or this would spin.
      Require(taken > 0 || decoder.buffered() < 2 * dxl::kMaxPacketSize, "Feed makes progress");
    }
    pos += chunk;
  }
  decoder.Flush();
  Require(decoder.buffered() == 0, "Flush empties the buffer");
  return packets;
}

void CheckFastSyncRead(const dxl::Packet& packet) {
  constexpr std::size_t kEntries = 64;
  std::array<dxl::FastReplyEntry, kEntries + 1> entries{};
  for (std::size_t data_length = 0; data_length <= 8; ++data_length) {
    for (std::size_t count = 1; count < kEntries; ++count) {
      const std::size_t expected = (1 + data_length) + (count - 1) * (4 + data_length);
      const dxl::FastReplyEntry sentinel{0xA5, 0x5A, nullptr};
      entries[count] = sentinel;
      const bool ok = dxl::ParseFastSyncReadReply(packet, data_length, entries.data(), count);
      Require(ok == (packet.is_status() && packet.id == dxl::kBroadcastId &&
                     packet.param_count == expected),
              "Fast Sync Read parses exactly the layout its length allows");
      Require(entries[count].error == 0xA5 && entries[count].id == 0x5A &&
                  entries[count].data == nullptr,
              "no entry written beyond count");
      if (!ok) continue;
      const std::uint8_t* begin = packet.params.data();
      const std::uint8_t* end = begin + packet.param_count;
      Require(entries[0].error == packet.error, "first entry's error is the packet's");
      for (std::size_t k = 0; k < count; ++k) {
        Require(entries[k].data != nullptr && entries[k].data > begin &&
                    entries[k].data + data_length <= end,
                "entry data inside the parameters");
        Require(entries[k].id == entries[k].data[-1], "entry ID precedes its data");
      }
      Require(entries[count - 1].data + data_length == end, "last entry ends the parameters");
    }
  }
}

void CheckReencode(const dxl::Packet& packet) {
  static dxl::PacketBuffer buffer;
  const bool encoded =
      packet.is_status()
          ? dxl::EncodeStatus(packet.id, packet.error, packet.params.data(), packet.param_count,
                              buffer)
          : dxl::EncodePacket(packet.id, static_cast<dxl::Instruction>(packet.instruction),
                              packet.params.data(), packet.param_count, buffer);
  if (!encoded) return;  // stuffing made it larger than a packet may be
  static dxl::Decoder decoder;
  decoder = dxl::Decoder();
  Require(decoder.Feed(buffer.data(), buffer.size) == buffer.size, "re-encoded packet fits");
  static dxl::Packet back;
  Require(decoder.Next(back), "re-encoded packet decodes");
  Require(SamePacket(back, packet), "re-encoded packet decodes to itself");
  Require(!decoder.Next(back) && decoder.buffered() == 0, "nothing after the re-encoded packet");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const std::uint8_t unstuffed_mask = data[0];
  std::uint32_t state = 0x9E3779B9u ^ data[1];
  data += 2;
  size -= 2;

  const auto whole = DecodeAll(data, size, unstuffed_mask, [] { return SIZE_MAX; });
  const auto chunked = DecodeAll(data, size, unstuffed_mask, [&state] {
    state ^= state << 13;  // xorshift32: chunk sizes 1..64, fixed by the input
    state ^= state >> 17;
    state ^= state << 5;
    return std::size_t{1} + state % 64;
  });
  Require(whole.size() == chunked.size(), "chunking does not change the packet count");
  for (std::size_t i = 0; i < whole.size(); ++i) {
    Require(SamePacket(whole[i], chunked[i]), "chunking does not change a packet");
    CheckFastSyncRead(whole[i]);
    if ((unstuffed_mask & 0x80) == 0) CheckReencode(whole[i]);
  }
  return 0;
}
