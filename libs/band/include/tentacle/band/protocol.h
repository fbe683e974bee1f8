// Host side of the tactor band protocol (docs/tactor-band.md): typed builders, the encoder and a
// streaming decoder over firmware/tactor_band/band_frame.h, the C code the band itself runs, so
// host and firmware cannot drift apart. Frames are ASCII lines with a CRC-16/IBM-3740:
// "$S,7,255,128,0*87BC\r\n". No allocation: a frame lives in a fixed buffer.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "band_frame.h"

namespace tentacle::band {

inline constexpr std::size_t kMaxTactors = BAND_MAX_TACTORS;
inline constexpr int kProtocolVersion = BAND_PROTOCOL_VERSION;
inline constexpr int kDefaultBaud = 115200;
inline constexpr int kDefaultHeartbeatTimeoutMs = 200;

/// One message of any type; the C struct of band_frame.h (fields a type does not use are 0).
using Message = band_message;

enum class MessageType : char {
  kSet = BAND_SET,
  kHeartbeat = BAND_HEARTBEAT,
  kAllOff = BAND_ALL_OFF,
  kQuery = BAND_QUERY,
  kAck = BAND_ACK,
  kInfo = BAND_INFO,
  kError = BAND_ERROR,
};

/// What the decoder dropped; kBadChecksum..kTruncated are also the codes of an E reply.
enum class Issue : std::uint8_t {
  kNone = BAND_ISSUE_NONE,
  kBadChecksum = BAND_ISSUE_BAD_CHECKSUM,
  kMalformed = BAND_ISSUE_MALFORMED,
  kOverlong = BAND_ISSUE_OVERLONG,
  kUnknownType = BAND_ISSUE_UNKNOWN_TYPE,
  kBadValue = BAND_ISSUE_BAD_VALUE,
  kTruncated = BAND_ISSUE_TRUNCATED,
  kGarbage = BAND_ISSUE_GARBAGE,
};
inline constexpr std::size_t kIssueCount = BAND_ISSUE_COUNT;

/// "bad checksum", "truncated frame", ...; "error code N" for a code this host does not know.
const char* IssueName(Issue issue);

/// CRC-16/IBM-3740 (poly 0x1021, init 0xFFFF); Crc16("123456789") == 0x29B1.
std::uint16_t Crc16(const std::uint8_t* data, std::size_t size);

Message MakeSet(std::uint16_t seq, const std::uint8_t* intensity, std::size_t count);
Message MakeHeartbeat(std::uint16_t seq);
Message MakeAllOff(std::uint16_t seq);
Message MakeQuery(std::uint16_t seq);
Message MakeAck(std::uint16_t seq, std::uint16_t timeouts, const std::uint8_t* intensity,
                std::size_t count);
Message MakeInfo(std::uint16_t seq, std::size_t tactors, std::uint16_t heartbeat_timeout_ms,
                 std::uint16_t version = BAND_PROTOCOL_VERSION);
/// An E reply; without `seq` for a frame too damaged to name one.
Message MakeError(Issue issue, std::optional<std::uint16_t> seq = std::nullopt);

/// Field-by-field equality (unused fields included, they are 0 in every decoded message).
bool SameMessage(const Message& a, const Message& b);
/// "S seq 7: 255 128 0", "E bad checksum", ... for logs and test failures.
std::string Describe(const Message& message);

/// One encoded frame, '$' to "\r\n".
struct Frame {
  std::array<char, BAND_FRAME_CAPACITY> bytes{};
  std::size_t size = 0;
  const std::uint8_t* data() const { return reinterpret_cast<const std::uint8_t*>(bytes.data()); }
  std::string_view text() const { return {bytes.data(), size}; }
};

/// Encodes `message`; false (and an empty frame) when a field is out of range.
bool Encode(const Message& message, Frame& out);

/// Streaming decoder: push bytes as they arrive. Fixed buffer, no allocation; after garbage, a
/// truncated or overlong frame or a bad checksum it resynchronises on the next '$'.
class Decoder {
 public:
  enum class Result {
    kNothing = BAND_PUSH_NOTHING,
    kMessage = BAND_PUSH_MESSAGE,
    kIssue = BAND_PUSH_ISSUE
  };

  Decoder() { band_decoder_init(&state_); }

  /// kMessage: `message` holds a valid message. kIssue: something was dropped, last_issue() says
  /// what (a run of garbage is reported once, at its first byte).
  Result Push(std::uint8_t byte, Message& message) {
    return static_cast<Result>(band_decoder_push(&state_, byte, &message));
  }
  /// The line went quiet: a frame still open is dropped as truncated (kIssue).
  Result Flush() { return static_cast<Result>(band_decoder_flush(&state_)); }
  void Reset() { band_decoder_init(&state_); }

  Issue last_issue() const { return static_cast<Issue>(state_.last_issue); }
  /// The seq of the frame behind the last issue, when the frame was intact enough to name it.
  std::optional<std::uint16_t> issue_seq() const {
    if (state_.issue_has_seq == 0) return std::nullopt;
    return state_.issue_seq;
  }
  bool in_frame() const { return state_.state == BAND_STATE_FRAME; }
  std::uint32_t messages() const { return state_.messages; }
  std::uint32_t garbage_bytes() const { return state_.garbage_bytes; }
  /// Dropped frames of one kind (garbage: runs).
  std::uint32_t issues(Issue issue) const { return state_.issues[static_cast<std::size_t>(issue)]; }

 private:
  band_decoder state_;
};

}  // namespace tentacle::band
