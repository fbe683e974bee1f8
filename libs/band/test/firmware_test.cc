// The Arduino sketch itself, compiled on the host against a fake core (test/arduino/Arduino.h):
// it answers frames over Serial, drives the PWM pins with the onset kick, and lets go of every
// pin when the heartbeat stops.
#include <gtest/gtest.h>

#include <string>

#include "tactor_band.ino"  // NOLINT(bugprone-suspicious-include): the sketch is the unit here

namespace {

class FirmwareTest : public ::testing::Test {
 protected:
  void SetUp() override {
    fake_arduino::now_ms = 5000;
    fake_arduino::pwm.clear();
    Serial.input.clear();
    Serial.output.clear();
    setup();
  }
  // Queues `text`, runs one loop() and returns what the sketch wrote.
  std::string Exchange(const std::string& text) {
    Serial.output.clear();
    Serial.input.insert(Serial.input.end(), text.begin(), text.end());
    loop();
    return Serial.output;
  }
  void RunFor(std::uint32_t ms) {
    for (std::uint32_t i = 0; i < ms; ++i) {
      ++fake_arduino::now_ms;
      loop();
    }
  }
  int Pwm(int pin) { return fake_arduino::pwm.at(pin); }
};

TEST_F(FirmwareTest, StartsWithEveryTactorOffAt115200Baud) {
  EXPECT_EQ(Serial.baud(), 115200u);
  for (int pin : {9, 10, 11}) {
    EXPECT_EQ(fake_arduino::pin_mode.at(pin), OUTPUT);
    EXPECT_EQ(Pwm(pin), 0);
  }
}

TEST_F(FirmwareTest, AnswersTheWorkedFramesOfTheDocs) {
  EXPECT_EQ(Exchange("$Q,1*C09B\r\n"), "$I,1,3,200,1*3AAC\r\n");
  EXPECT_EQ(Exchange("$S,7,255,128,0*87BC\r\n"), "$A,7,0,255,128,0*B52F\r\n");
  EXPECT_EQ(Exchange("$S,7,255,128,1*87BC\r\n"), "$E,1*5F38\r\n");
}

TEST_F(FirmwareTest, OnsetKickThenCommandedDutyThenOffWhenHeartbeatStops) {
  Exchange("$S,7,255,128,0*87BC\r\n");
  EXPECT_EQ(Pwm(9), 255);
  EXPECT_EQ(Pwm(10), 255);  // kicked to full duty to spin the ERM up
  EXPECT_EQ(Pwm(11), 0);
  RunFor(kOnsetKickMs);
  EXPECT_EQ(Pwm(10), 128);
  RunFor(kHeartbeatTimeoutMs - kOnsetKickMs - 1);
  EXPECT_EQ(Pwm(9), 255);  // 199 ms after the command: still on
  RunFor(1);
  EXPECT_EQ(Pwm(9), 0);
  EXPECT_EQ(Pwm(10), 0);
}

}  // namespace
