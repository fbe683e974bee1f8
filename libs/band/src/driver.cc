// Request/response over the serial port: one command in flight, resent with a new seq when its
// answer does not come, so a late answer to an earlier send can never be taken for the current
// one.
#include "tentacle/band/driver.h"

#include <algorithm>
#include <optional>
#include <stdexcept>

namespace tentacle::band {
namespace {

using std::chrono::steady_clock;

const char* CommandName(char type) {
  switch (type) {
    case BAND_SET:
      return "set (S)";
    case BAND_HEARTBEAT:
      return "heartbeat (H)";
    case BAND_ALL_OFF:
      return "all off (O)";
    case BAND_QUERY:
      return "query (Q)";
    default:
      return "command";
  }
}

std::string Pattern(const std::uint8_t* intensity, std::size_t count) {
  std::string text;
  for (std::size_t i = 0; i < count; ++i)
    text += (i == 0 ? "" : " ") + std::to_string(intensity[i]);
  return text;
}

}  // namespace

Driver::Driver(DriverConfig config) : config_(std::move(config)) {
  if (config_.attempts < 1 || config_.ack_timeout_ms < 1) {
    throw std::invalid_argument("tactor band: attempts and ack_timeout_ms must be >= 1");
  }
  if (config_.tactor_count > kMaxTactors) {
    throw std::invalid_argument("tactor band: at most " + std::to_string(kMaxTactors) +
                                " tactors, not " + std::to_string(config_.tactor_count));
  }
  try {
    port_ = serial::SerialPort(config_.device, config_.baud);
  } catch (const serial::SerialError& error) {
    throw BandError(BandError::Kind::kOpen, std::string("tactor band: ") + error.what());
  }
  const int open_attempts = std::max(
      config_.attempts,
      (std::max(config_.open_timeout_ms, 0) + config_.ack_timeout_ms - 1) / config_.ack_timeout_ms);
  const Message info = Transact(MakeQuery(0), BAND_INFO, open_attempts);
  if (info.version != kProtocolVersion) {
    throw BandError(BandError::Kind::kProtocol, "tactor band on " + config_.device +
                                                    " speaks protocol " +
                                                    std::to_string(info.version) + ", this host " +
                                                    std::to_string(kProtocolVersion));
  }
  if (config_.tactor_count != 0 && info.tactors != config_.tactor_count) {
    throw BandError(BandError::Kind::kProtocol,
                    "tactor band on " + config_.device + " has " + std::to_string(info.tactors) +
                        " tactors, configured " + std::to_string(config_.tactor_count));
  }
  info_.tactor_count = info.tactors;
  info_.heartbeat_timeout_ms = info.heartbeat_timeout_ms;
  info_.protocol_version = info.version;
  AllOff();
}

Driver::~Driver() { Stop(); }

const BandState& Driver::Set(const std::uint8_t* intensity, std::size_t count) {
  if (count > info_.tactor_count) {
    throw std::invalid_argument("tactor band: " + std::to_string(count) +
                                " intensities for a band of " + std::to_string(info_.tactor_count) +
                                " tactors");
  }
  // Always the whole pattern, so the ack can be checked tactor by tactor.
  std::array<std::uint8_t, kMaxTactors> pattern{};
  std::copy(intensity, intensity + count, pattern.begin());
  const Message ack =
      Transact(MakeSet(0, pattern.data(), info_.tactor_count), BAND_ACK, config_.attempts);
  if (!std::equal(pattern.begin(), pattern.begin() + info_.tactor_count, ack.intensity)) {
    throw BandError(BandError::Kind::kProtocol,
                    "tactor band on " + config_.device + " acknowledged " +
                        Pattern(ack.intensity, ack.count) + " but was commanded " +
                        Pattern(pattern.data(), info_.tactor_count));
  }
  return TakeAck(ack);
}

const BandState& Driver::Set(std::initializer_list<std::uint8_t> intensity) {
  return Set(intensity.begin(), intensity.size());
}

const BandState& Driver::Heartbeat() {
  return TakeAck(Transact(MakeHeartbeat(0), BAND_ACK, config_.attempts));
}

bool Driver::HeartbeatIfDue() {
  if (steady_clock::now() - state_.ack_time < heartbeat_interval()) return false;
  Heartbeat();
  return true;
}

const BandState& Driver::AllOff() {
  const Message ack = Transact(MakeAllOff(0), BAND_ACK, config_.attempts);
  if (std::any_of(ack.intensity, ack.intensity + ack.count, [](std::uint8_t v) { return v; })) {
    throw BandError(BandError::Kind::kProtocol, "tactor band on " + config_.device +
                                                    " acknowledged all off with " +
                                                    Pattern(ack.intensity, ack.count));
  }
  return TakeAck(ack);
}

void Driver::Stop() noexcept {
  if (!port_.is_open()) return;
  try {
    Transact(MakeAllOff(0), BAND_ACK, 1);
  } catch (...) {
    // Best effort: a band that does not hear this turns itself off when the heartbeat lapses.
  }
  port_.Close();
}

std::chrono::milliseconds Driver::heartbeat_interval() const {
  return std::chrono::milliseconds(std::max(1, info_.heartbeat_timeout_ms / 4));
}

const BandState& Driver::TakeAck(const Message& ack) {
  if (ack.count != info_.tactor_count) {
    throw BandError(BandError::Kind::kProtocol, "tactor band on " + config_.device +
                                                    " acknowledged " + std::to_string(ack.count) +
                                                    " tactors, it reported " +
                                                    std::to_string(info_.tactor_count));
  }
  state_.tactor_count = ack.count;
  state_.intensity.fill(0);
  std::copy(ack.intensity, ack.intensity + ack.count, state_.intensity.begin());
  state_.timeouts = ack.timeouts;
  state_.seq = ack.seq;
  state_.ack_time = steady_clock::now();
  state_.ack_realtime_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::system_clock::now().time_since_epoch())
                               .count();
  ++counters_.commands;
  return state_;
}

void Driver::Vanished(const serial::SerialError& error) {
  port_.Close();
  throw BandError(BandError::Kind::kVanished,
                  "tactor band on " + config_.device + " disappeared: " + error.what());
}

Message Driver::Transact(Message command, char reply_type, int attempts) {
  if (!port_.is_open()) {
    throw BandError(BandError::Kind::kOpen,
                    "tactor band driver for " + config_.device + " is stopped");
  }
  std::optional<Issue> error_reply;  // E replies without seq: our frame arrived damaged
  std::optional<Issue> damaged;      // frames from the band that did not decode
  for (int attempt = 0; attempt < attempts; ++attempt) {
    command.seq = next_seq_++;
    Frame frame;
    if (!Encode(command, frame)) {
      throw std::invalid_argument("tactor band: cannot encode " + Describe(command));
    }
    try {
      port_.Write(frame.data(), frame.size);
    } catch (const serial::SerialError& error) {
      Vanished(error);
    }
    ++counters_.sends;
    if (attempt > 0) ++counters_.resends;
    const auto deadline = steady_clock::now() + std::chrono::milliseconds(config_.ack_timeout_ms);
    std::optional<Message> answer;
    for (auto now = steady_clock::now(); !answer && now < deadline; now = steady_clock::now()) {
      std::uint8_t buffer[256];
      std::size_t size = 0;
      try {
        size = port_.Read(buffer, sizeof(buffer),
                          std::chrono::duration_cast<std::chrono::microseconds>(deadline - now));
      } catch (const serial::SerialError& error) {
        Vanished(error);
      }
      // Everything read is decoded, also bytes after the answer, so the decoder stays in step.
      for (std::size_t i = 0; i < size; ++i) {
        Message m;
        const Decoder::Result result = decoder_.Push(buffer[i], m);
        if (result == Decoder::Result::kIssue) {
          if (decoder_.last_issue() != Issue::kGarbage) {
            ++counters_.dropped_frames;
            damaged = decoder_.last_issue();
          }
          continue;
        }
        if (result != Decoder::Result::kMessage) continue;
        if (m.type == BAND_ERROR) {
          ++counters_.error_replies;
          if (m.has_seq != 0 && m.seq == command.seq) {
            throw BandError(BandError::Kind::kRejected, "tactor band on " + config_.device +
                                                            " refused " + Describe(command) + ": " +
                                                            IssueName(static_cast<Issue>(m.error)));
          }
          if (m.has_seq == 0) error_reply = static_cast<Issue>(m.error);
          continue;
        }
        if (m.type == reply_type && m.seq == command.seq && !answer) {
          answer = m;
        } else {
          ++counters_.stale_replies;
        }
      }
    }
    counters_.garbage_bytes = decoder_.garbage_bytes();
    if (answer) return *answer;
  }
  std::string message = "tactor band on " + config_.device + " is silent: no answer to " +
                        CommandName(command.type) + " in " + std::to_string(attempts) +
                        " sends of " + std::to_string(config_.ack_timeout_ms) + " ms each";
  if (error_reply) {
    message += "; it reported damaged frames from the host (last: " +
               std::string(IssueName(*error_reply)) + ")";
  }
  if (damaged)
    message += "; damaged frames from the band (last: " + std::string(IssueName(*damaged)) + ")";
  throw BandError(BandError::Kind::kSilent, message);
}

}  // namespace tentacle::band
