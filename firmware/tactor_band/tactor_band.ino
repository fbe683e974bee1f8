// Tactor band firmware (Arduino Uno/Nano or any board with PWM pins): answers the host's frames
// over USB serial with band_device.h, the same protocol code the host library and the simulator
// run, and drives one ERM vibration motor per tactor by PWM through a transistor (README.md).
// Every tactor goes off when the host's commands stop for kHeartbeatTimeoutMs, and a watchdog
// resets a hung board, which boots with every output low.
#include <Arduino.h>
#ifdef __AVR__
#include <avr/wdt.h>
#endif

#include "band_device.h"

// One PWM pin per tactor, tactor 1 first. On an Uno/Nano, 9/10 (timer 1) and 11 (timer 2) leave
// timer 0, which millis() uses, alone. Up to BAND_MAX_TACTORS entries.
static const uint8_t kTactorPins[] = {9, 10, 11};
static const uint8_t kTactorCount = sizeof(kTactorPins) / sizeof(kTactorPins[0]);
static const uint16_t kHeartbeatTimeoutMs = 200;
static const unsigned long kBaud = 115200;
// An ERM needs a moment of full drive to spin up, and users notice the onset of a tactor more
// than its steady vibration (paper, haptic results): a tactor that starts gets this long at full
// duty before its commanded intensity. 0 turns it off. The ack reports the commanded intensity.
static const uint16_t kOnsetKickMs = 20;

static band_device g_band;
static uint8_t g_previous[BAND_MAX_TACTORS];
static uint8_t g_kicking[BAND_MAX_TACTORS];
static uint32_t g_kick_start_ms[BAND_MAX_TACTORS];

static void DriveOutputs(uint32_t now_ms) {
  for (uint8_t k = 0; k < kTactorCount; ++k) {
    const uint8_t level = g_band.intensity[k];
    if (level != 0 && g_previous[k] == 0 && kOnsetKickMs > 0) {
      g_kicking[k] = 1;
      g_kick_start_ms[k] = now_ms;
    }
    if (level == 0 || static_cast<uint32_t>(now_ms - g_kick_start_ms[k]) >= kOnsetKickMs) {
      g_kicking[k] = 0;
    }
    g_previous[k] = level;
    analogWrite(kTactorPins[k], g_kicking[k] ? 255 : level);
  }
}

void setup() {
  for (uint8_t k = 0; k < kTactorCount; ++k) {
    pinMode(kTactorPins[k], OUTPUT);
    analogWrite(kTactorPins[k], 0);
    g_previous[k] = 0;
    g_kicking[k] = 0;
  }
  band_device_init(&g_band, kTactorCount, kHeartbeatTimeoutMs, millis());
  Serial.begin(kBaud);
#ifdef __AVR__
  wdt_enable(WDTO_250MS);
#endif
}

void loop() {
  char reply[BAND_FRAME_CAPACITY];
  while (Serial.available() > 0) {
    const int byte = Serial.read();
    if (byte < 0) break;
    const size_t size =
        band_device_on_byte(&g_band, static_cast<uint8_t>(byte), millis(), reply, sizeof(reply));
    if (size > 0) Serial.write(reinterpret_cast<const uint8_t*>(reply), size);
    // Apply each command as soon as its line ends: the onset time is what the user feels.
    DriveOutputs(millis());
  }
  band_device_tick(&g_band, millis());
  DriveOutputs(millis());
#ifdef __AVR__
  wdt_reset();
#endif
}
