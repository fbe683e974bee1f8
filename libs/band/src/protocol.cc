// Typed builders and names over the shared C frame code.
#include "tentacle/band/protocol.h"

#include <cstring>

namespace tentacle::band {
namespace {

Message Blank(char type, std::uint16_t seq) {
  Message m;
  band_message_clear(&m);
  m.type = type;
  m.has_seq = 1;
  m.seq = seq;
  return m;
}

void CopyIntensities(Message& m, const std::uint8_t* intensity, std::size_t count) {
  // An out-of-range count is kept as given (clamped to the array) so Encode refuses it.
  m.count = static_cast<std::uint8_t>(count > 255 ? 255 : count);
  for (std::size_t i = 0; i < count && i < kMaxTactors; ++i) m.intensity[i] = intensity[i];
}

}  // namespace

const char* IssueName(Issue issue) {
  switch (issue) {
    case Issue::kNone:
      return "none";
    case Issue::kBadChecksum:
      return "bad checksum";
    case Issue::kMalformed:
      return "malformed frame";
    case Issue::kOverlong:
      return "overlong frame";
    case Issue::kUnknownType:
      return "unknown message type";
    case Issue::kBadValue:
      return "field count or value out of range";
    case Issue::kTruncated:
      return "truncated frame";
    case Issue::kGarbage:
      return "garbage between frames";
  }
  return "unknown error code";
}

std::uint16_t Crc16(const std::uint8_t* data, std::size_t size) { return band_crc16(data, size); }

Message MakeSet(std::uint16_t seq, const std::uint8_t* intensity, std::size_t count) {
  Message m = Blank(BAND_SET, seq);
  CopyIntensities(m, intensity, count);
  return m;
}

Message MakeHeartbeat(std::uint16_t seq) { return Blank(BAND_HEARTBEAT, seq); }
Message MakeAllOff(std::uint16_t seq) { return Blank(BAND_ALL_OFF, seq); }
Message MakeQuery(std::uint16_t seq) { return Blank(BAND_QUERY, seq); }

Message MakeAck(std::uint16_t seq, std::uint16_t timeouts, const std::uint8_t* intensity,
                std::size_t count) {
  Message m = Blank(BAND_ACK, seq);
  m.timeouts = timeouts;
  CopyIntensities(m, intensity, count);
  return m;
}

Message MakeInfo(std::uint16_t seq, std::size_t tactors, std::uint16_t heartbeat_timeout_ms,
                 std::uint16_t version) {
  Message m = Blank(BAND_INFO, seq);
  m.tactors = static_cast<std::uint8_t>(tactors > 255 ? 255 : tactors);
  m.heartbeat_timeout_ms = heartbeat_timeout_ms;
  m.version = version;
  return m;
}

Message MakeError(Issue issue, std::optional<std::uint16_t> seq) {
  Message m = Blank(BAND_ERROR, seq.value_or(0));
  m.has_seq = seq.has_value() ? 1 : 0;
  m.error = static_cast<std::uint8_t>(issue);
  return m;
}

bool SameMessage(const Message& a, const Message& b) {
  return a.type == b.type && a.has_seq == b.has_seq && a.seq == b.seq && a.count == b.count &&
         std::memcmp(a.intensity, b.intensity, sizeof(a.intensity)) == 0 &&
         a.timeouts == b.timeouts && a.tactors == b.tactors &&
         a.heartbeat_timeout_ms == b.heartbeat_timeout_ms && a.version == b.version &&
         a.error == b.error;
}

std::string Describe(const Message& m) {
  std::string text(1, m.type);
  if (m.type == BAND_ERROR) {
    text += std::string(" ") + IssueName(static_cast<Issue>(m.error));
    if (m.has_seq != 0) text += " (seq " + std::to_string(m.seq) + ")";
    return text;
  }
  text += " seq " + std::to_string(m.seq);
  if (m.type == BAND_ACK) text += " timeouts " + std::to_string(m.timeouts);
  if (m.type == BAND_SET || m.type == BAND_ACK) {
    text += ":";
    for (std::size_t i = 0; i < m.count && i < kMaxTactors; ++i) {
      text += " " + std::to_string(m.intensity[i]);
    }
  }
  if (m.type == BAND_INFO) {
    text += ": " + std::to_string(m.tactors) + " tactors, heartbeat timeout " +
            std::to_string(m.heartbeat_timeout_ms) + " ms, protocol " + std::to_string(m.version);
  }
  return text;
}

bool Encode(const Message& message, Frame& out) {
  out.size = band_encode(&message, out.bytes.data(), out.bytes.size());
  return out.size > 0;
}

}  // namespace tentacle::band
