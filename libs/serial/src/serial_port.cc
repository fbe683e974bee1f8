// termios raw serial port with poll()-based timeouts.
#include "tentacle/serial/serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace tentacle::serial {

namespace detail {
int SetBaudTermios2(int fd, int baud);
}

namespace {
std::string Errno(const std::string& what, int error) { return what + ": " + std::strerror(error); }
}  // namespace

void ConfigureRaw(int fd, int baud, const std::string& name) {
  if (baud < 1200 || baud > 12'000'000) {
    throw SerialError(name + ": baud rate " + std::to_string(baud) + " is out of range");
  }
  termios tio{};
  if (tcgetattr(fd, &tio) != 0) throw SerialError(Errno(name + ": tcgetattr", errno));
  cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CRTSCTS);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (tcsetattr(fd, TCSANOW, &tio) != 0) throw SerialError(Errno(name + ": tcsetattr", errno));
  const int error = detail::SetBaudTermios2(fd, baud);
  if (error != 0) {
    throw SerialError(
        Errno(name + ": the port does not take " + std::to_string(baud) + " baud", error));
  }
}

SerialPort::SerialPort(const std::string& path, int baud) : path_(path), baud_(baud) {
  fd_ = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) throw SerialError(Errno("cannot open serial port " + path, errno));
  try {
    ConfigureRaw(fd_, baud, path);
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
  Flush();
}

SerialPort::~SerialPort() { Close(); }

SerialPort::SerialPort(SerialPort&& other) noexcept
    : fd_(other.fd_), path_(std::move(other.path_)), baud_(other.baud_) {
  other.fd_ = -1;
}

SerialPort& SerialPort::operator=(SerialPort&& other) noexcept {
  if (this != &other) {
    Close();
    fd_ = other.fd_;
    path_ = std::move(other.path_);
    baud_ = other.baud_;
    other.fd_ = -1;
  }
  return *this;
}

void SerialPort::SetBaud(int baud) {
  if (fd_ < 0) throw SerialError("serial port is not open");
  ConfigureRaw(fd_, baud, path_);
  baud_ = baud;
}

void SerialPort::Write(const std::uint8_t* data, std::size_t size) {
  if (fd_ < 0) throw SerialError("serial port " + path_ + " is not open");
  std::size_t written = 0;
  while (written < size) {
    ssize_t n = ::write(fd_, data + written, size - written);
    if (n > 0) {
      written += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      pollfd pfd{fd_, POLLOUT, 0};
      int r = ::poll(&pfd, 1, 1000);
      if (r == 0) throw SerialError("serial port " + path_ + ": write timed out");
      if (r > 0 && (pfd.revents & (POLLHUP | POLLERR)) != 0) {
        throw SerialError("serial port " + path_ + ": device disappeared");
      }
      continue;
    }
    throw SerialError(Errno("serial port " + path_ + ": device disappeared (write)", errno));
  }
}

std::size_t SerialPort::Read(std::uint8_t* buffer, std::size_t capacity,
                             std::chrono::microseconds timeout) {
  if (fd_ < 0) throw SerialError("serial port " + path_ + " is not open");
  pollfd pfd{fd_, POLLIN, 0};
  const int timeout_ms = static_cast<int>((timeout.count() + 999) / 1000);
  while (true) {
    int r = ::poll(&pfd, 1, timeout_ms);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) throw SerialError(Errno("serial port " + path_ + ": poll", errno));
    if (r == 0) return 0;
    break;
  }
  ssize_t n = ::read(fd_, buffer, capacity);
  if (n > 0) return static_cast<std::size_t>(n);
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
  if ((pfd.revents & POLLHUP) != 0 || n == 0 || errno == EIO) {
    throw SerialError("serial port " + path_ + ": device disappeared");
  }
  throw SerialError(Errno("serial port " + path_ + ": read", errno));
}

void SerialPort::Flush() {
  // TCIFLUSH, not TCIOFLUSH: flushing the output too dropped a Sync Write still in the tty's
  // queue whenever the next transaction came before the kernel had passed it on (the goal lost,
  // the servos standing for up to a second; the simulator's test caught it on a pty whose
  // transfer work ran late).
  if (fd_ >= 0) tcflush(fd_, TCIFLUSH);
}

void SerialPort::Close() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

std::chrono::nanoseconds SerialPort::ByteTime() const {
  const int baud = baud_ > 0 ? baud_ : 57600;
  return std::chrono::nanoseconds(10'000'000'000LL / baud);
}

}  // namespace tentacle::serial
