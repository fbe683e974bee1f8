/* Tactor band frames, shared word for word by the band firmware (C99 or Arduino C++) and the host
 * library tentacle::band (C++17): CRC-16, the message struct, the encoder and a byte-at-a-time
 * decoder that resynchronises after garbage, truncation, overlong lines and bad checksums and says
 * which. Static inline functions only, no allocation, no stdio: it fits an 8-bit AVR.
 *
 * A frame is one ASCII line, so a lab can read the traffic in any serial terminal:
 *
 *     $<TYPE>,<n>,<n>...*<CRC>\r\n      e.g.  $S,7,255,128,0*87BC\r\n
 *
 * The CRC is CRC-16/IBM-3740 (poly 0x1021, init 0xFFFF, no reflection, no final xor; check value
 * of "123456789": 0x29B1) over the characters between '$' and '*', as 4 hex digits. '$' always
 * starts a new frame and '\n' always ends one, so a lost byte costs at most two frames.
 * docs/tactor-band.md is the protocol reference.
 */
#pragma once

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
#define BAND_CAST(type, value) (static_cast<type>(value))
#else
#define BAND_CAST(type, value) ((type)(value))
#endif

#define BAND_PROTOCOL_VERSION 1
#define BAND_MAX_TACTORS 8
/* Characters a frame may hold between '$' and '\n' ('*', CRC and an optional '\r' included). The
 * longest valid frame (an ack for 8 tactors with 5-digit counters) needs 51. */
#define BAND_MAX_BODY 56
/* Bytes an encoded frame needs: '$', body, '\n' and a terminating NUL. */
#define BAND_FRAME_CAPACITY 64
/* Decimal fields after the type: an ack has seq, timeouts and up to 8 intensities. */
#define BAND_MAX_FIELDS 10

/* Message types. Commands, host to band: */
#define BAND_SET 'S'       /* $S,seq,i1[,i2..i8]: tactor k to intensity ik, the rest off */
#define BAND_HEARTBEAT 'H' /* $H,seq: keep the current pattern */
#define BAND_ALL_OFF 'O'   /* $O,seq: everything off now */
#define BAND_QUERY 'Q'     /* $Q,seq: ask for I */
/* Replies, band to host (never answered, so a looped-back line cannot ping-pong): */
#define BAND_ACK 'A'   /* $A,seq,timeouts,i1..iN: the state after the command, all N tactors */
#define BAND_INFO 'I'  /* $I,seq,tactors,heartbeat_timeout_ms,version */
#define BAND_ERROR 'E' /* $E,code[,seq]: a frame was refused; seq when the frame was intact */

/* What the decoder dropped. 1..6 are also the codes an E reply carries. */
enum {
  BAND_ISSUE_NONE = 0,
  BAND_ISSUE_BAD_CHECKSUM = 1, /* the CRC did not match */
  BAND_ISSUE_MALFORMED = 2,    /* no "*XXXX", a control byte, an empty field, a leading zero */
  BAND_ISSUE_OVERLONG = 3,     /* no '\n' within BAND_MAX_BODY characters */
  BAND_ISSUE_UNKNOWN_TYPE = 4, /* intact frame of a type nobody defined */
  BAND_ISSUE_BAD_VALUE = 5,    /* intact frame, wrong field count or a value out of range */
  BAND_ISSUE_TRUNCATED = 6,    /* a new '$' (or silence, on flush) before the '\n' */
  BAND_ISSUE_GARBAGE = 7,      /* bytes outside any frame; never answered */
  BAND_ISSUE_COUNT = 8
};

/* Decoder results. */
#define BAND_PUSH_NOTHING 0
#define BAND_PUSH_MESSAGE 1
#define BAND_PUSH_ISSUE 2

/* One message, any type; fields that a type does not use are 0. */
typedef struct band_message {
  char type;                           /* BAND_SET ... BAND_ERROR */
  uint8_t has_seq;                     /* 1 except on an E reply for a damaged frame */
  uint16_t seq;                        /* echoed by the reply, wraps at 65535 */
  uint8_t count;                       /* S, A: intensities given, 1..BAND_MAX_TACTORS */
  uint8_t intensity[BAND_MAX_TACTORS]; /* S, A: tactor 1..count, 0 off .. 255 full */
  uint16_t timeouts;                   /* A: heartbeat lapses that turned tactors off (wraps) */
  uint8_t tactors;                     /* I: tactors the band drives */
  uint16_t heartbeat_timeout_ms;       /* I: silence after which the band turns all off, ms */
  uint16_t version;                    /* I: BAND_PROTOCOL_VERSION of the band */
  uint8_t error;                       /* E: BAND_ISSUE_* code */
} band_message;

typedef struct band_decoder {
  char body[BAND_MAX_BODY]; /* the frame being received, after '$' */
  uint8_t size;
  uint8_t state;
  uint8_t last_issue;    /* BAND_ISSUE_* of the last BAND_PUSH_ISSUE */
  uint8_t issue_has_seq; /* the dropped frame was intact enough to name its seq */
  uint16_t issue_seq;
  uint32_t messages;                 /* frames accepted */
  uint32_t garbage_bytes;            /* bytes outside any frame (line endings excluded) */
  uint32_t issues[BAND_ISSUE_COUNT]; /* by BAND_ISSUE_*; garbage counts runs, not bytes */
} band_decoder;

/* Decoder states. */
#define BAND_STATE_IDLE 0    /* between frames */
#define BAND_STATE_GARBAGE 1 /* inside a run of garbage (already reported) */
#define BAND_STATE_FRAME 2   /* after '$' */
#define BAND_STATE_SKIP 3    /* rest of a frame already reported as broken, up to '\n' or '$' */

static inline uint16_t band_crc16_update(uint16_t crc, uint8_t byte) {
  int bit;
  crc = BAND_CAST(uint16_t, crc ^ BAND_CAST(uint16_t, byte << 8));
  for (bit = 0; bit < 8; ++bit) {
    const unsigned shifted = BAND_CAST(unsigned, crc) << 1;
    crc = BAND_CAST(uint16_t, (crc & 0x8000u) ? shifted ^ 0x1021u : shifted);
  }
  return crc;
}

/* CRC-16/IBM-3740 of `size` bytes. */
static inline uint16_t band_crc16(const uint8_t* data, size_t size) {
  uint16_t crc = 0xFFFFu;
  size_t i;
  for (i = 0; i < size; ++i) crc = band_crc16_update(crc, data[i]);
  return crc;
}

static inline void band_message_clear(band_message* m) {
  size_t i;
  m->type = 0;
  m->has_seq = 0;
  m->seq = 0;
  m->count = 0;
  for (i = 0; i < BAND_MAX_TACTORS; ++i) m->intensity[i] = 0;
  m->timeouts = 0;
  m->tactors = 0;
  m->heartbeat_timeout_ms = 0;
  m->version = 0;
  m->error = 0;
}

/* BAND_ISSUE_NONE when `m` is a message of a known type with every field in range, otherwise
 * BAND_ISSUE_UNKNOWN_TYPE or BAND_ISSUE_BAD_VALUE. */
static inline int band_message_check(const band_message* m) {
  switch (m->type) {
    case BAND_SET:
    case BAND_ACK:
      return (m->count >= 1 && m->count <= BAND_MAX_TACTORS) ? BAND_ISSUE_NONE
                                                             : BAND_ISSUE_BAD_VALUE;
    case BAND_HEARTBEAT:
    case BAND_ALL_OFF:
    case BAND_QUERY:
      return BAND_ISSUE_NONE;
    case BAND_INFO:
      return (m->tactors >= 1 && m->tactors <= BAND_MAX_TACTORS && m->heartbeat_timeout_ms >= 1)
                 ? BAND_ISSUE_NONE
                 : BAND_ISSUE_BAD_VALUE;
    case BAND_ERROR:
      return m->error >= 1 ? BAND_ISSUE_NONE : BAND_ISSUE_BAD_VALUE;
    default:
      return BAND_ISSUE_UNKNOWN_TYPE;
  }
}

/* Appends ",<value>" in decimal; returns the new position. `out` has room (checked by caller). */
static inline size_t band_put_field(char* out, size_t pos, uint16_t value) {
  char digits[5];
  size_t n = 0;
  out[pos++] = ',';
  do {
    digits[n++] = BAND_CAST(char, '0' + value % 10u);
    value = BAND_CAST(uint16_t, value / 10u);
  } while (value != 0);
  while (n > 0) out[pos++] = digits[--n];
  return pos;
}

static inline char band_hex_digit(unsigned value) {
  return BAND_CAST(char, value < 10u ? '0' + value : 'A' + (value - 10u));
}

/* Encodes `m` as "$...*XXXX\r\n" plus a NUL into `out`; returns the frame's length without the
 * NUL, or 0 when `m` is invalid or `capacity` is below BAND_FRAME_CAPACITY. */
static inline size_t band_encode(const band_message* m, char* out, size_t capacity) {
  size_t pos = 0;
  size_t i;
  uint16_t crc;
  if (capacity < BAND_FRAME_CAPACITY || band_message_check(m) != BAND_ISSUE_NONE) return 0;
  out[pos++] = '$';
  out[pos++] = m->type;
  switch (m->type) {
    case BAND_SET:
      pos = band_put_field(out, pos, m->seq);
      for (i = 0; i < m->count; ++i) pos = band_put_field(out, pos, m->intensity[i]);
      break;
    case BAND_ACK:
      pos = band_put_field(out, pos, m->seq);
      pos = band_put_field(out, pos, m->timeouts);
      for (i = 0; i < m->count; ++i) pos = band_put_field(out, pos, m->intensity[i]);
      break;
    case BAND_INFO:
      pos = band_put_field(out, pos, m->seq);
      pos = band_put_field(out, pos, m->tactors);
      pos = band_put_field(out, pos, m->heartbeat_timeout_ms);
      pos = band_put_field(out, pos, m->version);
      break;
    case BAND_ERROR:
      pos = band_put_field(out, pos, m->error);
      if (m->has_seq) pos = band_put_field(out, pos, m->seq);
      break;
    default: /* H, O, Q */
      pos = band_put_field(out, pos, m->seq);
      break;
  }
  crc = band_crc16(BAND_CAST(const uint8_t*, BAND_CAST(const void*, out + 1)), pos - 1);
  out[pos++] = '*';
  for (i = 0; i < 4; ++i) out[pos++] = band_hex_digit((crc >> (12 - 4 * i)) & 0xFu);
  out[pos++] = '\r';
  out[pos++] = '\n';
  out[pos] = '\0';
  return pos;
}

/* Parses the text between '$' and '*' into `m`. Returns BAND_ISSUE_NONE or the reason it is not
 * a message; `*has_seq`/`*seq` tell the seq as soon as the first field of a non-E frame parsed, so
 * a refusal can name it. */
static inline int band_parse_payload(const char* p, size_t size, band_message* m, uint8_t* has_seq,
                                     uint16_t* seq) {
  uint32_t fields[BAND_MAX_FIELDS];
  size_t count = 0;
  size_t pos = 1;
  size_t i;
  band_message_clear(m);
  *has_seq = 0;
  *seq = 0;
  if (size < 1 || p[0] < 'A' || p[0] > 'Z') return BAND_ISSUE_MALFORMED;
  while (pos < size) {
    size_t start;
    uint32_t value = 0;
    if (p[pos] != ',') return BAND_ISSUE_MALFORMED;
    start = ++pos;
    while (pos < size && p[pos] >= '0' && p[pos] <= '9') {
      /* Saturate: anything above 65535 is out of range whatever its length. */
      if (value <= 65535u) value = value * 10u + BAND_CAST(uint32_t, p[pos] - '0');
      ++pos;
    }
    if (pos == start || (p[start] == '0' && pos - start > 1)) return BAND_ISSUE_MALFORMED;
    if (count == BAND_MAX_FIELDS || value > 65535u) return BAND_ISSUE_BAD_VALUE;
    if (count == 0 && p[0] != BAND_ERROR) {
      *has_seq = 1;
      *seq = BAND_CAST(uint16_t, value);
    }
    fields[count++] = value;
  }
  m->type = p[0];
  switch (p[0]) {
    case BAND_SET:
    case BAND_ACK: {
      const size_t first = p[0] == BAND_SET ? 1u : 2u;
      if (count < first + 1 || count > first + BAND_MAX_TACTORS) return BAND_ISSUE_BAD_VALUE;
      for (i = first; i < count; ++i) {
        if (fields[i] > 255u) return BAND_ISSUE_BAD_VALUE;
        m->intensity[i - first] = BAND_CAST(uint8_t, fields[i]);
      }
      m->count = BAND_CAST(uint8_t, count - first);
      if (p[0] == BAND_ACK) m->timeouts = BAND_CAST(uint16_t, fields[1]);
      break;
    }
    case BAND_HEARTBEAT:
    case BAND_ALL_OFF:
    case BAND_QUERY:
      if (count != 1) return BAND_ISSUE_BAD_VALUE;
      break;
    case BAND_INFO:
      if (count != 4 || fields[1] < 1 || fields[1] > BAND_MAX_TACTORS || fields[2] < 1) {
        return BAND_ISSUE_BAD_VALUE;
      }
      m->tactors = BAND_CAST(uint8_t, fields[1]);
      m->heartbeat_timeout_ms = BAND_CAST(uint16_t, fields[2]);
      m->version = BAND_CAST(uint16_t, fields[3]);
      break;
    case BAND_ERROR:
      if (count < 1 || count > 2 || fields[0] < 1 || fields[0] > 255u) return BAND_ISSUE_BAD_VALUE;
      m->error = BAND_CAST(uint8_t, fields[0]);
      if (count == 2) {
        m->has_seq = 1;
        m->seq = BAND_CAST(uint16_t, fields[1]);
      }
      return BAND_ISSUE_NONE;
    default:
      return BAND_ISSUE_UNKNOWN_TYPE;
  }
  m->has_seq = 1;
  m->seq = BAND_CAST(uint16_t, fields[0]);
  return BAND_ISSUE_NONE;
}

static inline void band_decoder_init(band_decoder* d) {
  size_t i;
  d->size = 0;
  d->state = BAND_STATE_IDLE;
  d->last_issue = BAND_ISSUE_NONE;
  d->issue_has_seq = 0;
  d->issue_seq = 0;
  d->messages = 0;
  d->garbage_bytes = 0;
  for (i = 0; i < BAND_ISSUE_COUNT; ++i) d->issues[i] = 0;
}

static inline int band_decoder_issue(band_decoder* d, int issue, uint8_t has_seq, uint16_t seq) {
  d->last_issue = BAND_CAST(uint8_t, issue);
  d->issue_has_seq = has_seq;
  d->issue_seq = seq;
  ++d->issues[issue];
  return BAND_PUSH_ISSUE;
}

static inline int band_hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

/* A '\n' ended the frame in d->body: check "*XXXX", the CRC, then the fields. */
static inline int band_decoder_finish(band_decoder* d, band_message* out) {
  size_t n = d->size;
  size_t payload;
  size_t i;
  uint16_t given = 0;
  uint8_t has_seq = 0;
  uint16_t seq = 0;
  int issue;
  if (n > 0 && d->body[n - 1] == '\r') --n;
  if (n < 6 || d->body[n - 5] != '*') return band_decoder_issue(d, BAND_ISSUE_MALFORMED, 0, 0);
  payload = n - 5;
  for (i = payload + 1; i < n; ++i) {
    const int v = band_hex_value(d->body[i]);
    if (v < 0) return band_decoder_issue(d, BAND_ISSUE_MALFORMED, 0, 0);
    given = BAND_CAST(uint16_t, (given << 4) | BAND_CAST(uint16_t, v));
  }
  if (band_crc16(BAND_CAST(const uint8_t*, BAND_CAST(const void*, d->body)), payload) != given) {
    return band_decoder_issue(d, BAND_ISSUE_BAD_CHECKSUM, 0, 0);
  }
  issue = band_parse_payload(d->body, payload, out, &has_seq, &seq);
  if (issue != BAND_ISSUE_NONE) return band_decoder_issue(d, issue, has_seq, seq);
  ++d->messages;
  return BAND_PUSH_MESSAGE;
}

/* Feeds one received byte. BAND_PUSH_MESSAGE: `out` holds a valid message. BAND_PUSH_ISSUE:
 * something was dropped, d->last_issue says what (a garbage run is reported at its first byte).
 * Otherwise BAND_PUSH_NOTHING. `out` may be changed whatever the result. */
static inline int band_decoder_push(band_decoder* d, uint8_t byte, band_message* out) {
  if (byte == '$') {
    const int was_in_frame = d->state == BAND_STATE_FRAME;
    d->state = BAND_STATE_FRAME;
    d->size = 0;
    return was_in_frame ? band_decoder_issue(d, BAND_ISSUE_TRUNCATED, 0, 0) : BAND_PUSH_NOTHING;
  }
  switch (d->state) {
    case BAND_STATE_FRAME:
      if (byte == '\n') {
        d->state = BAND_STATE_IDLE;
        return band_decoder_finish(d, out);
      }
      if ((byte < 0x20 && byte != '\r') || byte > 0x7E) {
        d->state = BAND_STATE_SKIP;
        return band_decoder_issue(d, BAND_ISSUE_MALFORMED, 0, 0);
      }
      if (d->size == BAND_MAX_BODY) {
        d->state = BAND_STATE_SKIP;
        return band_decoder_issue(d, BAND_ISSUE_OVERLONG, 0, 0);
      }
      d->body[d->size++] = BAND_CAST(char, byte);
      return BAND_PUSH_NOTHING;
    case BAND_STATE_SKIP:
      if (byte == '\n') d->state = BAND_STATE_IDLE;
      return BAND_PUSH_NOTHING;
    default: /* idle or garbage */
      if (byte == '\r' || byte == '\n') {
        d->state = BAND_STATE_IDLE; /* blank lines from a terminal are not garbage */
        return BAND_PUSH_NOTHING;
      }
      ++d->garbage_bytes;
      if (d->state == BAND_STATE_GARBAGE) return BAND_PUSH_NOTHING;
      d->state = BAND_STATE_GARBAGE;
      return band_decoder_issue(d, BAND_ISSUE_GARBAGE, 0, 0);
  }
}

/* The line went quiet: a frame still open is dropped as truncated (BAND_PUSH_ISSUE). */
static inline int band_decoder_flush(band_decoder* d) {
  const int was_in_frame = d->state == BAND_STATE_FRAME;
  d->state = BAND_STATE_IDLE;
  d->size = 0;
  return was_in_frame ? band_decoder_issue(d, BAND_ISSUE_TRUNCATED, 0, 0) : BAND_PUSH_NOTHING;
}
