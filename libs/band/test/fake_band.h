// An in-process tactor band on a pty for driver tests: band_device.h (the firmware's logic) in a
// thread, with faults on demand: silence, damaged replies, refusals, raw bytes, and a device that
// vanishes.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "band_device.h"
#include "tentacle/serial/pty.h"

namespace tentacle::band::testing {

class FakeBand {
 public:
  explicit FakeBand(std::uint8_t tactors = 3, std::uint16_t heartbeat_timeout_ms = 200);
  ~FakeBand();
  FakeBand(const FakeBand&) = delete;
  FakeBand& operator=(const FakeBand&) = delete;

  const std::string& device() const { return device_; }

  /// Reads and runs the logic but sends nothing.
  void set_silent(bool silent) { silent_ = silent; }
  /// Flips one bit in each of the next `count` replies.
  void CorruptNextReplies(int count) { corrupt_ = count; }
  /// Answers the next set (S) with "$E,5,seq" instead of applying it.
  void RefuseNextSet() { refuse_set_ = true; }
  /// Writes `bytes` to the host as they are.
  void SendRaw(const std::string& bytes);
  /// The device disappears: the pty is closed and the thread ends.
  void Vanish();

  std::vector<std::uint8_t> intensity();
  std::uint32_t commands();

 private:
  void Run();
  void Write(const char* data, std::size_t size);

  std::unique_ptr<serial::Pty> pty_;
  std::string device_;
  std::mutex mutex_;  // guards band_ and writes to the pty
  band_device band_{};
  band_decoder sniffer_{};
  std::atomic<bool> stop_{false};
  std::atomic<bool> silent_{false};
  std::atomic<int> corrupt_{0};
  std::atomic<bool> refuse_set_{false};
  std::thread thread_;
};

}  // namespace tentacle::band::testing
