/* band_frame.h and band_device.h compiled as plain C99, as the firmware compiles them: the CRC
 * check value, the worked set frame, decoding it, and a query answered by the band logic. */
#include <stdio.h>
#include <string.h>

#include "band_device.h"

static int g_passed = 0;
static int g_failed = 0;

static void Check(int ok, const char* what) {
  if (ok) {
    ++g_passed;
  } else {
    ++g_failed;
    fprintf(stderr, "FAILED: %s\n", what);
  }
}

static void TestCrc(void) {
  const char* check = "123456789";
  Check(band_crc16((const uint8_t*)check, strlen(check)) == 0x29B1u, "CRC check value 0x29B1");
}

static void TestWorkedSetFrame(void) {
  band_message m;
  band_message decoded;
  band_decoder decoder;
  char frame[BAND_FRAME_CAPACITY];
  size_t size;
  size_t i;
  int messages = 0;
  band_message_clear(&m);
  m.type = BAND_SET;
  m.has_seq = 1;
  m.seq = 7;
  m.count = 3;
  m.intensity[0] = 255;
  m.intensity[1] = 128;
  m.intensity[2] = 0;
  size = band_encode(&m, frame, sizeof(frame));
  Check(size == 21 && strcmp(frame, "$S,7,255,128,0*87BC\r\n") == 0, "worked set frame");
  band_decoder_init(&decoder);
  for (i = 0; i < size; ++i) {
    if (band_decoder_push(&decoder, (uint8_t)frame[i], &decoded) == BAND_PUSH_MESSAGE) ++messages;
  }
  Check(messages == 1 && decoded.type == BAND_SET && decoded.seq == 7 && decoded.count == 3 &&
            decoded.intensity[0] == 255 && decoded.intensity[1] == 128,
        "worked set frame decodes back");
}

static void TestDeviceAnswersQuery(void) {
  band_device device;
  const char* query = "$Q,1*C09B\r\n";
  char reply[BAND_FRAME_CAPACITY];
  size_t size = 0;
  size_t i;
  band_device_init(&device, 3, 200, 0);
  for (i = 0; query[i] != '\0'; ++i) {
    size = band_device_on_byte(&device, (uint8_t)query[i], 5, reply, sizeof(reply));
  }
  Check(size > 0 && strcmp(reply, "$I,1,3,200,1*3AAC\r\n") == 0, "query answered with info");
}

int main(void) {
  TestCrc();
  TestWorkedSetFrame();
  TestDeviceAnswersQuery();
  printf("%d passed, %d failed\n", g_passed, g_failed);
  return g_failed == 0 ? 0 : 1;
}
