// A fake Arduino core for compiling firmware/tactor_band/tactor_band.ino on the host: a settable
// millisecond clock, recorded pin modes and PWM levels, and a Serial whose input the test fills
// and whose output it reads. Only what the sketch uses; types as on a 32-bit-long AVR.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <string>

constexpr std::uint8_t OUTPUT = 1;

namespace fake_arduino {
inline std::uint32_t now_ms = 0;
inline std::map<int, int> pin_mode;
inline std::map<int, int> pwm;  // last analogWrite per pin
}  // namespace fake_arduino

inline std::uint32_t millis() { return fake_arduino::now_ms; }
inline void pinMode(std::uint8_t pin, std::uint8_t mode) { fake_arduino::pin_mode[pin] = mode; }
inline void analogWrite(std::uint8_t pin, int value) { fake_arduino::pwm[pin] = value; }

class FakeSerial {
 public:
  void begin(unsigned long baud) { baud_ = baud; }
  int available() const { return static_cast<int>(input.size()); }
  int read() {
    if (input.empty()) return -1;
    const int byte = input.front();
    input.pop_front();
    return byte;
  }
  std::size_t write(const std::uint8_t* data, std::size_t size) {
    output.append(reinterpret_cast<const char*>(data), size);
    return size;
  }
  unsigned long baud() const { return baud_; }

  std::deque<std::uint8_t> input;
  std::string output;

 private:
  unsigned long baud_ = 0;
};

inline FakeSerial Serial;
