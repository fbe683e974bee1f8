/* The band's side of the protocol, shared by the firmware (tactor_band.ino) and the simulator
 * (tentacle-sim-band), so the simulator answers exactly as the band does: it applies commands,
 * builds the acks, infos and error replies, and turns every tactor off when the host's commands
 * stop for heartbeat_timeout_ms. Time is an input (a wrapping millisecond counter such as Arduino's
 * millis()); the caller drives the outputs from `intensity`.
 *
 * Rules (docs/tactor-band.md): every valid command (S, H, O, Q) restarts the heartbeat timer; a
 * damaged or refused frame does not. A reply (A, I, E) arriving at the band is ignored. Garbage
 * outside frames gets no answer; every other dropped frame gets "$E,code[,seq]".
 */
#pragma once

#include "band_frame.h"

typedef struct band_device {
  band_decoder decoder;
  uint8_t tactors;                     /* 1..BAND_MAX_TACTORS */
  uint16_t heartbeat_timeout_ms;       /* >= 1 */
  uint8_t intensity[BAND_MAX_TACTORS]; /* what the outputs should drive now, 0..255 */
  uint16_t timeouts;                   /* heartbeat lapses that turned tactors off (wraps) */
  uint32_t last_command_ms;            /* when the last valid command arrived */
  uint32_t commands;                   /* valid commands handled */
  uint32_t refusals;                   /* E replies sent */
} band_device;

static inline void band_device_init(band_device* d, uint8_t tactors, uint16_t heartbeat_timeout_ms,
                                    uint32_t now_ms) {
  size_t i;
  band_decoder_init(&d->decoder);
  d->tactors = BAND_CAST(
      uint8_t, tactors < 1 ? 1 : (tactors > BAND_MAX_TACTORS ? BAND_MAX_TACTORS : tactors));
  d->heartbeat_timeout_ms =
      BAND_CAST(uint16_t, heartbeat_timeout_ms < 1 ? 1 : heartbeat_timeout_ms);
  for (i = 0; i < BAND_MAX_TACTORS; ++i) d->intensity[i] = 0;
  d->timeouts = 0;
  d->last_command_ms = now_ms;
  d->commands = 0;
  d->refusals = 0;
}

static inline int band_device_any_on(const band_device* d) {
  size_t i;
  for (i = 0; i < d->tactors; ++i) {
    if (d->intensity[i] != 0) return 1;
  }
  return 0;
}

static inline void band_device_all_off(band_device* d) {
  size_t i;
  for (i = 0; i < BAND_MAX_TACTORS; ++i) d->intensity[i] = 0;
}

/* Milliseconds until the heartbeat lapses, 0 when it has; -1 when nothing is on (no deadline). */
static inline long band_device_ms_until_timeout(const band_device* d, uint32_t now_ms) {
  /* Unsigned difference: correct across the wrap of a 32-bit millisecond counter. */
  const uint32_t elapsed = BAND_CAST(uint32_t, now_ms - d->last_command_ms);
  if (!band_device_any_on(d)) return -1;
  return elapsed >= d->heartbeat_timeout_ms ? 0
                                            : BAND_CAST(long, d->heartbeat_timeout_ms - elapsed);
}

/* Call often. Returns 1 when the heartbeat has just lapsed and every tactor went off. */
static inline int band_device_tick(band_device* d, uint32_t now_ms) {
  if (band_device_ms_until_timeout(d, now_ms) != 0) return 0;
  band_device_all_off(d);
  d->timeouts = BAND_CAST(uint16_t, d->timeouts + 1u);
  return 1;
}

static inline size_t band_device_ack(const band_device* d, uint16_t seq, char* reply,
                                     size_t capacity) {
  band_message m;
  size_t i;
  band_message_clear(&m);
  m.type = BAND_ACK;
  m.has_seq = 1;
  m.seq = seq;
  m.timeouts = d->timeouts;
  m.count = d->tactors;
  for (i = 0; i < d->tactors; ++i) m.intensity[i] = d->intensity[i];
  return band_encode(&m, reply, capacity);
}

static inline size_t band_device_refuse(band_device* d, int issue, uint8_t has_seq, uint16_t seq,
                                        char* reply, size_t capacity) {
  band_message m;
  band_message_clear(&m);
  m.type = BAND_ERROR;
  m.error = BAND_CAST(uint8_t, issue);
  m.has_seq = has_seq;
  m.seq = has_seq ? seq : 0;
  ++d->refusals;
  return band_encode(&m, reply, capacity);
}

/* Feeds one byte received at `now_ms`. When it completes a frame, writes the reply line into
 * `reply` (capacity >= BAND_FRAME_CAPACITY) and returns its length; otherwise returns 0. */
static inline size_t band_device_on_byte(band_device* d, uint8_t byte, uint32_t now_ms, char* reply,
                                         size_t capacity) {
  band_message in;
  int result;
  size_t i;
  /* A lapse that happened before this byte arrived counts first. */
  band_device_tick(d, now_ms);
  result = band_decoder_push(&d->decoder, byte, &in);
  if (result == BAND_PUSH_ISSUE) {
    if (d->decoder.last_issue == BAND_ISSUE_GARBAGE) return 0;
    return band_device_refuse(d, d->decoder.last_issue, d->decoder.issue_has_seq,
                              d->decoder.issue_seq, reply, capacity);
  }
  if (result != BAND_PUSH_MESSAGE) return 0;
  switch (in.type) {
    case BAND_SET:
      if (in.count > d->tactors) {
        return band_device_refuse(d, BAND_ISSUE_BAD_VALUE, 1, in.seq, reply, capacity);
      }
      /* The command is the whole pattern: a tactor it does not name goes off, so a lost command
       * can never leave a stale tactor running. */
      for (i = 0; i < BAND_MAX_TACTORS; ++i) d->intensity[i] = i < in.count ? in.intensity[i] : 0;
      break;
    case BAND_ALL_OFF:
      band_device_all_off(d);
      break;
    case BAND_HEARTBEAT:
    case BAND_QUERY:
      break;
    default:
      return 0; /* a reply (A, I, E): never answered */
  }
  d->last_command_ms = now_ms;
  ++d->commands;
  if (in.type == BAND_QUERY) {
    band_message info;
    band_message_clear(&info);
    info.type = BAND_INFO;
    info.has_seq = 1;
    info.seq = in.seq;
    info.tactors = d->tactors;
    info.heartbeat_timeout_ms = d->heartbeat_timeout_ms;
    info.version = BAND_PROTOCOL_VERSION;
    return band_encode(&info, reply, capacity);
  }
  return band_device_ack(d, in.seq, reply, capacity);
}
