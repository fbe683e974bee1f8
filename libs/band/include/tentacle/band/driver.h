// Host-side driver of the tactor band: opens its serial port, learns what the band is (Q -> I),
// sets intensities, sends heartbeats and checks every acknowledgement, so the caller always knows
// what is really vibrating. A band that stays silent, refuses a command or disappears (USB pulled,
// simulator killed) is a BandError that says which, never a hang. Stop() and the destructor turn
// every tactor off. Strict request/response: one command in flight, each acked before the next.
//
//   tentacle::band::DriverConfig config;
//   config.device = "/dev/ttyACM0";
//   tentacle::band::Driver band(config);
//   band.Set({255, 255});  // tactors 1 and 2 on, the rest off; returns the acked state
//   while (running) { ...; band.HeartbeatIfDue(); }
//
// Not thread-safe: one thread owns a Driver.
#pragma once

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <string>

#include "tentacle/band/protocol.h"
#include "tentacle/serial/serial_port.h"

namespace tentacle::band {

class BandError : public std::runtime_error {
 public:
  enum class Kind {
    kOpen,      ///< the serial port could not be opened
    kSilent,    ///< no valid answer within the attempts
    kVanished,  ///< the device went away (hang-up, EIO)
    kRejected,  ///< the band refused the command with an E reply naming its seq
    kProtocol,  ///< an answer that contradicts the command or the configuration
  };
  BandError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

struct DriverConfig {
  /// Serial device of the band (or the simulator's --link).
  std::string device;
  int baud = kDefaultBaud;
  /// Tactors the caller expects; the band must report the same. 0: take what the band reports.
  std::size_t tactor_count = 3;
  /// Wait for the answer to one send, ms. 115200 baud moves a frame in ~2 ms.
  int ack_timeout_ms = 50;
  /// Sends of one command (a new seq each) before the band counts as silent, >= 1.
  int attempts = 3;
  /// How long the first query is repeated before the band counts as silent, ms: an Arduino Uno
  /// resets when its port is opened and listens only after its bootloader (0.5..2 s).
  int open_timeout_ms = 2500;
};

/// What the band said it drives, from its last acknowledgement.
struct BandState {
  std::size_t tactor_count = 0;
  std::array<std::uint8_t, kMaxTactors> intensity{};  ///< per tactor, 0 off .. 255 full
  /// Heartbeat lapses the band counted since power-up (wraps at 65535): when it grows, the band
  /// had turned everything off by itself.
  std::uint16_t timeouts = 0;
  std::uint16_t seq = 0;  ///< of the acknowledged command
  std::chrono::steady_clock::time_point ack_time{};
  std::int64_t ack_realtime_ns = 0;  ///< CLOCK_REALTIME of the ack, ns
};

struct BandInfo {
  std::size_t tactor_count = 0;
  int heartbeat_timeout_ms = 0;
  int protocol_version = 0;
};

struct DriverCounters {
  std::uint64_t commands = 0;        ///< commands acknowledged
  std::uint64_t sends = 0;           ///< frames written, resends included
  std::uint64_t resends = 0;         ///< sends after an unanswered one
  std::uint64_t error_replies = 0;   ///< E replies received (damaged frames and refusals)
  std::uint64_t stale_replies = 0;   ///< replies to an earlier seq, ignored
  std::uint64_t dropped_frames = 0;  ///< damaged frames from the band (decoder issues)
  std::uint64_t garbage_bytes = 0;
};

class Driver {
 public:
  /// Opens the port, queries the band and turns everything off. Throws BandError.
  explicit Driver(DriverConfig config);
  /// Stop().
  ~Driver();
  Driver(const Driver&) = delete;
  Driver& operator=(const Driver&) = delete;

  /// Tactor k (1-based) to intensity[k - 1]; tactors beyond `count` off. Returns the acked state.
  const BandState& Set(const std::uint8_t* intensity, std::size_t count);
  const BandState& Set(std::initializer_list<std::uint8_t> intensity);
  /// Keeps the current pattern alive (the band turns everything off heartbeat_timeout_ms after
  /// the last command).
  const BandState& Heartbeat();
  /// Sends a heartbeat when heartbeat_interval() has passed since the last acknowledged command;
  /// true when it did.
  bool HeartbeatIfDue();
  const BandState& AllOff();
  /// All off (one attempt, errors swallowed) and close. Idempotent; later commands throw.
  void Stop() noexcept;

  bool is_open() const { return port_.is_open(); }
  const std::string& device() const { return config_.device; }
  const BandInfo& info() const { return info_; }
  const BandState& state() const { return state_; }
  const DriverCounters& counters() const { return counters_; }
  /// A quarter of the band's heartbeat timeout: three heartbeats may be lost before it lapses.
  std::chrono::milliseconds heartbeat_interval() const;

 private:
  /// Sends `command` (seq filled in) until the reply of type `reply_type` with its seq arrives.
  Message Transact(Message command, char reply_type, int attempts);
  const BandState& TakeAck(const Message& ack);
  [[noreturn]] void Vanished(const serial::SerialError& error);

  DriverConfig config_;
  serial::SerialPort port_;
  Decoder decoder_;
  BandInfo info_;
  BandState state_;
  DriverCounters counters_;
  std::uint16_t next_seq_ = 1;
};

}  // namespace tentacle::band
