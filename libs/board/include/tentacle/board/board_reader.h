// The host side of the acquisition board: opens its serial port (a USB adapter, a UART or the
// simulator's pty), decodes frames with a timeout, and turns a board that goes silent or
// disappears into a BoardError that says which and names the port, never a hang.
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "tentacle/board/frame.h"
#include "tentacle/serial/serial_port.h"

namespace tentacle::board {

class BoardError : public std::runtime_error {
 public:
  enum class Kind {
    kOpenFailed,   ///< the port could not be opened or configured
    kSilent,       ///< no valid frame for longer than the silence timeout
    kDisappeared,  ///< the device vanished (unplugged, simulator ended: hang-up, EIO)
  };
  BoardError(Kind kind, const std::string& what) : std::runtime_error(what), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

struct BoardReaderOptions {
  /// The firmware's rate; a pty ignores it.
  int baud = 1'000'000;
  /// A board streaming at 1 kHz that sends no valid frame for this long is broken (or sends
  /// only garbage): Read() throws kSilent.
  std::chrono::milliseconds silence_timeout{250};
  /// Allowed before the first frame: opening the port of an Uno resets it, and its bootloader
  /// waits about 1.5 s before the sketch starts.
  std::chrono::milliseconds startup_timeout{2500};
};

class BoardReader {
 public:
  /// Opens `path`; throws BoardError(kOpenFailed).
  explicit BoardReader(const std::string& path, BoardReaderOptions options = {});

  /// Waits up to `timeout` for the next frame. Returns false when none arrived in that time
  /// (bytes that did arrive stay buffered). Throws BoardError(kDisappeared) when the device is
  /// gone, BoardError(kSilent) when no valid frame has arrived for options.silence_timeout since
  /// the last one (options.startup_timeout since opening, before the first). Allocates nothing
  /// unless it throws.
  bool Read(Frame& frame, std::chrono::microseconds timeout);

  const std::string& path() const { return port_.path(); }
  const FrameDecoder& decoder() const { return decoder_; }
  const DecoderStats& stats() const { return decoder_.stats(); }
  /// Frames handed out by Read().
  std::uint64_t frames() const { return decoder_.stats().frames; }

 private:
  /// Feeds what is pending into the decoder; true when all of it was taken.
  bool FeedPending();
  [[noreturn]] void ThrowDisappeared();

  serial::SerialPort port_;
  BoardReaderOptions options_;
  FrameDecoder decoder_;
  std::array<std::uint8_t, 1024> pending_{};
  std::size_t pending_offset_ = 0;
  std::size_t pending_size_ = 0;
  std::chrono::steady_clock::time_point last_frame_time_;
  bool reported_silence_ = false;
  bool gone_ = false;  // the device vanished; only buffered frames are left
  bool partial_dropped_ = false;
  std::string gone_cause_;
};

}  // namespace tentacle::board
