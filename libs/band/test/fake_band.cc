// The fake band's thread: poll the pty master, feed band_device, write its replies.
#include "fake_band.h"

#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <cstring>

namespace tentacle::band::testing {
namespace {

std::uint32_t NowMs() {
  return static_cast<std::uint32_t>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                        std::chrono::steady_clock::now().time_since_epoch())
                                        .count());
}

}  // namespace

FakeBand::FakeBand(std::uint8_t tactors, std::uint16_t heartbeat_timeout_ms)
    : pty_(std::make_unique<serial::Pty>()), device_(pty_->device_path()) {
  band_device_init(&band_, tactors, heartbeat_timeout_ms, NowMs());
  band_decoder_init(&sniffer_);
  thread_ = std::thread([this] { Run(); });
}

FakeBand::~FakeBand() { Vanish(); }

void FakeBand::Vanish() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  std::lock_guard<std::mutex> lock(mutex_);
  pty_.reset();
}

void FakeBand::SendRaw(const std::string& bytes) {
  std::lock_guard<std::mutex> lock(mutex_);
  Write(bytes.data(), bytes.size());
}

std::vector<std::uint8_t> FakeBand::intensity() {
  std::lock_guard<std::mutex> lock(mutex_);
  return {band_.intensity, band_.intensity + band_.tactors};
}

std::uint32_t FakeBand::commands() {
  std::lock_guard<std::mutex> lock(mutex_);
  return band_.commands;
}

void FakeBand::Write(const char* data, std::size_t size) {
  if (!pty_) return;
  std::size_t done = 0;
  for (int tries = 0; done < size && tries < 1000; ++tries) {
    const ssize_t n = ::write(pty_->master_fd(), data + done, size - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
    } else {
      usleep(100);
    }
  }
}

void FakeBand::Run() {
  const int fd = pty_->master_fd();
  while (!stop_) {
    pollfd pfd{fd, POLLIN, 0};
    if (::poll(&pfd, 1, 5) <= 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      band_device_tick(&band_, NowMs());
      continue;
    }
    std::uint8_t buffer[256];
    const ssize_t n = ::read(fd, buffer, sizeof(buffer));
    if (n <= 0) continue;
    std::lock_guard<std::mutex> lock(mutex_);
    for (ssize_t i = 0; i < n; ++i) {
      char reply[BAND_FRAME_CAPACITY];
      // A second decoder sees the same bytes, to tell which command a reply answers.
      band_message seen;
      const bool complete = band_decoder_push(&sniffer_, buffer[i], &seen) == BAND_PUSH_MESSAGE;
      std::uint8_t before[BAND_MAX_TACTORS];
      std::memcpy(before, band_.intensity, sizeof(before));
      std::size_t size = band_device_on_byte(&band_, buffer[i], NowMs(), reply, sizeof(reply));
      if (complete && seen.type == BAND_SET && refuse_set_.exchange(false)) {
        std::memcpy(band_.intensity, before, sizeof(before));
        band_message refusal;
        band_message_clear(&refusal);
        refusal.type = BAND_ERROR;
        refusal.error = BAND_ISSUE_BAD_VALUE;
        refusal.has_seq = 1;
        refusal.seq = seen.seq;
        size = band_encode(&refusal, reply, sizeof(reply));
      }
      if (size == 0 || silent_) continue;
      if (corrupt_ > 0) {
        --corrupt_;
        reply[size / 2] = static_cast<char>(reply[size / 2] ^ 0x04);
      }
      Write(reply, size);
    }
  }
}

}  // namespace tentacle::band::testing
