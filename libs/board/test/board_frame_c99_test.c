/* board_frame.h compiled as strict C99 (as the sketch's C-compatible contract promises): the
 * CRC check values and worked example 1 of docs/acquisition-board.md, encode and check. */
#include <stdio.h>
#include <string.h>

#include "board_frame.h"

static int failures = 0;

static void Expect(int condition, const char* what) {
  if (!condition) {
    fprintf(stderr, "FAILED: %s\n", what);
    ++failures;
  }
}

int main(void) {
  const uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  const uint8_t expected[16] = {0xA5, 0x5A, 0x01, 0x04, 0xE8, 0x03, 0x00, 0x00,
                                0x01, 0x01, 0x0A, 0xE8, 0x00, 0x02, 0x71, 0x1C};
  const uint16_t sample = 512;
  const uint16_t too_big = 1024;
  uint8_t frame[BOARD_FRAME_MAX_SIZE];
  size_t size;

  Expect(board_frame_crc8(check, sizeof(check)) == 0xF4, "CRC-8 check value 0xF4");
  Expect(board_frame_crc16(check, sizeof(check)) == 0x29B1, "CRC-16 check value 0x29B1");
  size = board_frame_encode(frame, sizeof(frame), BOARD_FRAME_FLAG_SYNTHETIC, 1000u, 1, 1, 10,
                            &sample);
  Expect(size == 16 && memcmp(frame, expected, 16) == 0, "worked example 1 byte for byte");
  Expect(board_frame_check_header(frame) == BOARD_FRAME_OK, "header checks");
  Expect(board_frame_check_body(frame) == BOARD_FRAME_OK, "body checks");
  frame[13] ^= 0x01;
  Expect(board_frame_check_body(frame) == BOARD_FRAME_ERR_CRC, "a flipped bit fails the CRC");
  frame[5] ^= 0x01;
  Expect(board_frame_check_header(frame) == BOARD_FRAME_ERR_HEADER_CHECK,
         "a flipped seq bit fails the header check");
  Expect(board_frame_encode(frame, sizeof(frame), 0, 0, 1, 1, 10, &too_big) == 0,
         "a sample beyond 10 bits is refused");
  Expect(board_frame_encode(frame, 15, 0, 0, 1, 1, 10, &sample) == 0, "no room, no frame");
  Expect(board_frame_encode(frame, sizeof(frame), 0, 0, 17, 1, 10, &sample) == 0,
         "17 channels are refused");
  if (failures == 0) printf("board_frame.h (C99): all checks passed\n");
  return failures == 0 ? 0 : 1;
}
