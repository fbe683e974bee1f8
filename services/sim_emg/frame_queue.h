// The simulated board's UART output: whole frames queued for a non-blocking pty master, dropped
// (and flagged) when the reader falls behind by more than the queue holds, as the board's small
// buffer would.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "tentacle/board/frame.h"

namespace tentacle::sim_emg {

class FrameQueue {
 public:
  /// Output queue for a reader that does not keep up: whole frames only, then frames are dropped.
  static constexpr std::size_t kQueueBytes = 64 * 1024;

  FrameQueue() : bytes_(kQueueBytes) {}
  /// False (frame dropped) when the reader has fallen this far behind.
  bool Push(const board::FrameBuffer& frame);
  /// Writes what the pty takes now.
  void Drain(int fd);
  std::size_t size() const { return size_; }

 private:
  std::vector<std::uint8_t> bytes_;
  std::size_t size_ = 0;
};

/// Bytes written to the pty that no reader has taken yet (through a never-read slave handle).
int UnreadBytes(int slave_fd);

}  // namespace tentacle::sim_emg
