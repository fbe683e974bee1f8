// Whole frames to the pty master without blocking the board clock.
#include "frame_queue.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace tentacle::sim_emg {

bool FrameQueue::Push(const board::FrameBuffer& frame) {
  if (size_ + frame.size > bytes_.size()) return false;
  std::memcpy(bytes_.data() + size_, frame.data(), frame.size);
  size_ += frame.size;
  return true;
}

void FrameQueue::Drain(int fd) {
  std::size_t written = 0;
  while (written < size_) {
    const ssize_t n = ::write(fd, bytes_.data() + written, size_ - written);
    if (n > 0) {
      written += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    break;  // EAGAIN: the slave's buffer is full; try again next tick
  }
  if (written > 0) {
    std::memmove(bytes_.data(), bytes_.data() + written, size_ - written);
    size_ -= written;
  }
}

int UnreadBytes(int slave_fd) {
  int pending = 0;
  if (slave_fd < 0 || ioctl(slave_fd, FIONREAD, &pending) != 0) return 0;
  return pending;
}

}  // namespace tentacle::sim_emg
