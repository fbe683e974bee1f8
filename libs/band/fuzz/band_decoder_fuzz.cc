// libFuzzer entry for the tactor band: arbitrary bytes through the decoder and through the band
// logic (band_device.h). Invariants: every accepted frame is in canonical form and re-encodes to
// the same bytes and the same message; every issue is a known one; the counters add up; every
// reply of the band is one valid A, I or E frame; no tactor beyond the band's count is ever on,
// and none is on once the heartbeat has lapsed. A broken invariant aborts (a crash to libFuzzer,
// a failed test to the replay test).
//
// Input: byte 0 picks the band's tactor count (1..8), byte 1 the clock step per byte (0..15 ms);
// the rest is the line.
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "band_device.h"
#include "tentacle/band/protocol.h"

namespace {

void Require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "band fuzz invariant broken: %s\n", what);
  std::abort();
}

// The body the decoder accepted, as the encoder would write it: "\r" dropped, hex uppercase.
bool IsCanonical(const band_decoder& decoder, const tentacle::band::Frame& frame) {
  std::size_t size = decoder.size;
  if (size > 0 && decoder.body[size - 1] == '\r') --size;
  // The frame is "$" + body + "\r\n".
  if (frame.size != size + 3) return false;
  for (std::size_t i = 0; i < size; ++i) {
    char c = decoder.body[i];
    if (i + 4 >= size) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (frame.bytes[i + 1] != c) return false;
  }
  return true;
}

void CheckReply(const char* reply, std::size_t size, const band_device& band) {
  Require(size < BAND_FRAME_CAPACITY, "reply fits its buffer");
  tentacle::band::Decoder host;
  tentacle::band::Message m{};
  int messages = 0;
  for (std::size_t i = 0; i < size; ++i) {
    const auto result = host.Push(static_cast<std::uint8_t>(reply[i]), m);
    Require(result != tentacle::band::Decoder::Result::kIssue, "reply decodes without issue");
    if (result == tentacle::band::Decoder::Result::kMessage) ++messages;
  }
  Require(messages == 1, "reply is exactly one frame");
  Require(m.type == BAND_ACK || m.type == BAND_INFO || m.type == BAND_ERROR, "reply type");
  if (m.type == BAND_ACK) Require(m.count == band.tactors, "ack covers every tactor");
  if (m.type == BAND_ERROR) {
    Require(m.error >= BAND_ISSUE_BAD_CHECKSUM && m.error <= BAND_ISSUE_TRUNCATED, "error code");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const auto tactors = static_cast<std::uint8_t>(1 + data[0] % BAND_MAX_TACTORS);
  const std::uint32_t step_ms = data[1] % 16u;
  data += 2;
  size -= 2;

  band_decoder decoder;
  band_decoder_init(&decoder);
  band_device band;
  std::uint32_t now_ms = 0xFFFFF000u;  // the clock wraps within long inputs
  band_device_init(&band, tactors, 200, now_ms);
  std::uint64_t messages = 0;
  std::uint64_t issues = 0;

  for (std::size_t i = 0; i < size; ++i) {
    band_message m;
    const int result = band_decoder_push(&decoder, data[i], &m);
    Require(decoder.size <= BAND_MAX_BODY, "body within its buffer");
    Require(decoder.state <= BAND_STATE_SKIP, "known state");
    if (result == BAND_PUSH_MESSAGE) {
      ++messages;
      tentacle::band::Frame frame;
      Require(tentacle::band::Encode(m, frame), "accepted message re-encodes");
      Require(IsCanonical(decoder, frame), "accepted frame is canonical");
      tentacle::band::Decoder again;
      tentacle::band::Message back{};
      int count = 0;
      for (std::size_t k = 0; k < frame.size; ++k) {
        if (again.Push(frame.data()[k], back) == tentacle::band::Decoder::Result::kMessage) ++count;
      }
      Require(count == 1 && tentacle::band::SameMessage(back, m), "re-encoded frame decodes back");
    } else if (result == BAND_PUSH_ISSUE) {
      ++issues;
      Require(
          decoder.last_issue >= BAND_ISSUE_BAD_CHECKSUM && decoder.last_issue <= BAND_ISSUE_GARBAGE,
          "known issue");
      Require(decoder.issue_has_seq == 0 || decoder.last_issue == BAND_ISSUE_MALFORMED ||
                  decoder.last_issue == BAND_ISSUE_UNKNOWN_TYPE ||
                  decoder.last_issue == BAND_ISSUE_BAD_VALUE,
              "only an intact frame names its seq");
    } else {
      Require(result == BAND_PUSH_NOTHING, "known result");
    }

    now_ms += step_ms;
    char reply[BAND_FRAME_CAPACITY];
    const std::size_t reply_size =
        band_device_on_byte(&band, data[i], now_ms, reply, sizeof(reply));
    if (reply_size > 0) CheckReply(reply, reply_size, band);
    for (std::size_t k = band.tactors; k < BAND_MAX_TACTORS; ++k) {
      Require(band.intensity[k] == 0, "no tactor beyond the band's count");
    }
    // The band's decoder saw the same bytes as ours: the same verdicts.
    Require(band.decoder.messages == decoder.messages, "band decodes the same frames");
  }

  band_device_tick(&band, now_ms + 200);
  Require(!band_device_any_on(&band), "all off once the heartbeat lapsed");
  if (band_decoder_flush(&decoder) == BAND_PUSH_ISSUE) ++issues;
  std::uint64_t by_kind = 0;
  for (int k = 1; k < BAND_ISSUE_COUNT; ++k) by_kind += decoder.issues[k];
  Require(by_kind == issues && decoder.messages == messages, "counters add up");
  return 0;
}
