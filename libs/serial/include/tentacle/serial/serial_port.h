// A serial port in raw mode (termios), the same on a USB adapter, a UART and a pseudo-terminal:
// any baud rate from 9600 to 4.5 Mbit/s (the non-standard ones through termios2 BOTHER), reads
// with timeouts, flush. A device that disappears mid-stream is a SerialError naming it, never a
// hang or a crash.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace tentacle::serial {

class SerialError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class SerialPort {
 public:
  SerialPort() = default;
  /// Opens `path` at `baud` bit/s, 8N1, raw, no flow control. Throws SerialError.
  SerialPort(const std::string& path, int baud);
  ~SerialPort();
  SerialPort(SerialPort&& other) noexcept;
  SerialPort& operator=(SerialPort&& other) noexcept;
  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;

  bool is_open() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }
  int baud() const { return baud_; }
  int fd() const { return fd_; }

  /// Changes the baud rate of an open port.
  void SetBaud(int baud);

  /// Writes all of `data`; throws SerialError when the device is gone.
  void Write(const std::uint8_t* data, std::size_t size);

  /// Reads what is available, waiting up to `timeout` for the first byte. Returns the number of
  /// bytes read (0 on timeout). Throws SerialError when the device is gone (hang-up, EIO).
  std::size_t Read(std::uint8_t* buffer, std::size_t capacity, std::chrono::microseconds timeout);

  /// Discards unread input (a late reply of an earlier transaction). Never the output: bytes
  /// written and not yet on the wire are instructions that must go out, such as a goal Sync
  /// Write, which has no reply, followed at once by the next transaction.
  void Flush();
  void Close();

  /// Time one byte takes on the wire at the current baud (10 bits per byte), for timeouts.
  std::chrono::nanoseconds ByteTime() const;

 private:
  int fd_ = -1;
  std::string path_;
  int baud_ = 0;
};

/// Applies raw 8N1 mode and `baud` to an open descriptor (used for both ends of a pty).
void ConfigureRaw(int fd, int baud, const std::string& name);

}  // namespace tentacle::serial
