// Tentacle acquisition board: samples BOARD_CHANNELS analog inputs (A0, A1, ...) at 1 kHz,
// paced by a Timer1 compare interrupt, and sends each tick as one frame of board_frame.h (the
// header the host decoder compiles too) over the UART at 1 Mbit/s, 8N1. Boards: Uno and Nano
// (ATmega328P, 16 MHz), Mega 2560. Wiring, building and flashing: README.md beside this file.
//
// Timing: the timer interrupt starts a conversion of channel 0; the ADC-complete interrupt
// stores it and starts the next channel, so no interrupt ever waits for the ADC. When the last
// channel is in, the samples go to a one-frame mailbox that loop() encodes and sends. If loop()
// has not emptied the mailbox by the next tick, that tick's samples are dropped and the next
// frame carries BOARD_FRAME_FLAG_OVERRUN; seq counts ticks, so the host also sees the gap.
#include <Arduino.h>
#include <avr/interrupt.h>
#include <avr/io.h>

#include "board_frame.h"

#ifndef BOARD_CHANNELS
#define BOARD_CHANNELS 1
#endif
#define BOARD_SAMPLE_RATE_HZ 1000UL
#define BOARD_BAUD 1000000UL
#define BOARD_ADC_BITS 10
#define BOARD_ADC_MAX ((1u << BOARD_ADC_BITS) - 1u)
#define BOARD_FRAME_BYTES (BOARD_FRAME_HEADER_SIZE + 2u * BOARD_CHANNELS + BOARD_FRAME_CRC_SIZE)
#define BOARD_HEARTBEAT_FRAMES 500u  // LED toggles once per 0.5 s while frames go out

// Up to 6 channels the ADC clock is 16 MHz / 128 = 125 kHz (full 10-bit accuracy, 104 us per
// conversion); more channels need /64 (250 kHz, 52 us, about 9.5 effective bits) to fit 1 ms.
#if BOARD_CHANNELS <= 6
#define BOARD_ADC_PRESCALER_BITS (_BV(ADPS2) | _BV(ADPS1) | _BV(ADPS0))
#define BOARD_ADC_CONVERSION_US 104UL
#else
#define BOARD_ADC_PRESCALER_BITS (_BV(ADPS2) | _BV(ADPS1))
#define BOARD_ADC_CONVERSION_US 52UL
#endif

#ifndef UDR0
#error "this sketch drives USART0 directly; the board needs one (Uno, Nano, Mega)"
#endif
#if F_CPU != 16000000UL
#error "the timer and baud settings assume a 16 MHz clock"
#endif

static_assert(BOARD_CHANNELS >= 1 && BOARD_CHANNELS <= NUM_ANALOG_INPUTS,
              "BOARD_CHANNELS must be 1..the board's analog inputs");
static_assert(BOARD_CHANNELS <= BOARD_FRAME_MAX_CHANNELS, "the frame carries 16 channels at most");
// Conversions of all channels must end well inside one tick (the first takes 25 ADC clocks).
static_assert(BOARD_ADC_CONVERSION_US * (BOARD_CHANNELS + 1) < 900UL,
              "too many channels for a 1 kHz tick");
// Each byte is 10 bits on the wire (start, 8 data, stop); keep the link below 90 % busy.
static_assert(BOARD_FRAME_BYTES * 10UL * BOARD_SAMPLE_RATE_HZ < BOARD_BAUD / 10UL * 9UL,
              "the baud rate does not carry these frames at this rate");

// Written by the ADC interrupt only.
static uint16_t g_acquiring[BOARD_CHANNELS];
static uint32_t g_tick = 0;      // seq of the next tick
static uint32_t g_tick_seq = 0;  // seq of the tick being converted
// Shared between the interrupts and loop().
static volatile uint8_t g_channel = BOARD_CHANNELS;  // channel converting; BOARD_CHANNELS: idle
static volatile uint8_t g_overrun = 0;
static volatile uint8_t g_mailbox_full = 0;
static uint16_t g_mailbox[BOARD_CHANNELS];
static volatile uint32_t g_mailbox_seq = 0;
static volatile uint8_t g_mailbox_flags = 0;

static void SelectChannel(uint8_t channel) {
  // AVcc reference; channels 8..15 (Mega) need MUX5 in ADCSRB.
  ADMUX = static_cast<uint8_t>(_BV(REFS0) | (channel & 0x07u));
#ifdef MUX5
  if (channel >= 8) {
    ADCSRB |= _BV(MUX5);
  } else {
    ADCSRB &= static_cast<uint8_t>(~_BV(MUX5));
  }
#endif
}

ISR(TIMER1_COMPA_vect) {
  const uint32_t seq = g_tick++;
  if (g_channel < BOARD_CHANNELS) {
    g_overrun = 1;  // the last tick's conversions are still running: skip this one
    return;
  }
  g_tick_seq = seq;
  g_channel = 0;
  SelectChannel(0);
  ADCSRA |= _BV(ADSC);
}

ISR(ADC_vect) {
  const uint8_t channel = g_channel;
  g_acquiring[channel] = ADC;
  if (channel + 1u < BOARD_CHANNELS) {
    g_channel = static_cast<uint8_t>(channel + 1u);
    SelectChannel(g_channel);
    ADCSRA |= _BV(ADSC);
    return;
  }
  g_channel = BOARD_CHANNELS;
  if (g_mailbox_full) {
    g_overrun = 1;  // loop() is still sending the previous frame: drop this tick
    return;
  }
  for (uint8_t c = 0; c < BOARD_CHANNELS; ++c) g_mailbox[c] = g_acquiring[c];
  g_mailbox_seq = g_tick_seq;
  g_mailbox_flags = g_overrun ? BOARD_FRAME_FLAG_OVERRUN : 0;
  g_overrun = 0;
  g_mailbox_full = 1;
}

static void SendByte(uint8_t byte) {
  while ((UCSR0A & _BV(UDRE0)) == 0) {
  }
  UDR0 = byte;
}

void setup() {
  pinMode(LED_BUILTIN, OUTPUT);
  noInterrupts();
  // USART0: double speed, UBRR = 16 MHz / (8 * 1 Mbit/s) - 1 = 1, exact (0 % error). 8N1, TX
  // only: the host never talks to the board.
  UCSR0A = _BV(U2X0);
  UBRR0 = static_cast<uint16_t>(F_CPU / (8UL * BOARD_BAUD) - 1UL);
  UCSR0B = _BV(TXEN0);
  UCSR0C = _BV(UCSZ01) | _BV(UCSZ00);
  // ADC on, interrupt on completion; digital input buffers off on the used pins (less noise).
  ADCSRA = static_cast<uint8_t>(_BV(ADEN) | _BV(ADIE) | BOARD_ADC_PRESCALER_BITS);
  ADCSRB = 0;
  for (uint8_t c = 0; c < BOARD_CHANNELS && c < 6; ++c) DIDR0 |= static_cast<uint8_t>(_BV(c));
  // Timer1, CTC on OCR1A, clock / 64 = 250 kHz: 250 counts per 1 ms tick. (This takes PWM on
  // pins 9 and 10 away; millis() on Timer0 keeps working.)
  TCCR1A = 0;
  TCCR1B = _BV(WGM12) | _BV(CS11) | _BV(CS10);
  OCR1A = static_cast<uint16_t>(F_CPU / 64UL / BOARD_SAMPLE_RATE_HZ - 1UL);
  TCNT1 = 0;
  TIMSK1 = _BV(OCIE1A);
  interrupts();
}

void loop() {
  static uint16_t frames_since_blink = 0;
  if (!g_mailbox_full) return;
  uint16_t samples[BOARD_CHANNELS];
  uint32_t seq;
  uint8_t flags;
  noInterrupts();
  for (uint8_t c = 0; c < BOARD_CHANNELS; ++c) samples[c] = g_mailbox[c];
  seq = g_mailbox_seq;
  flags = g_mailbox_flags;
  g_mailbox_full = 0;
  interrupts();

  for (uint8_t c = 0; c < BOARD_CHANNELS; ++c) {
    if (samples[c] == 0 || samples[c] == BOARD_ADC_MAX) flags |= BOARD_FRAME_FLAG_CLIPPED;
  }
  uint8_t frame[BOARD_FRAME_BYTES];
  const size_t size = board_frame_encode(frame, sizeof(frame), flags, seq, BOARD_CHANNELS, 1,
                                         BOARD_ADC_BITS, samples);
  // Sending takes 10 us per byte (160 us for one channel), inside the 1 ms tick.
  for (size_t i = 0; i < size; ++i) SendByte(frame[i]);

  if (++frames_since_blink >= BOARD_HEARTBEAT_FRAMES) {
    frames_since_blink = 0;
    digitalWrite(LED_BUILTIN, digitalRead(LED_BUILTIN) == HIGH ? LOW : HIGH);
  }
}
