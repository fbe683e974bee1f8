// tentacle-sim-band: a tactor band on a pty. It runs band_device.h, the firmware's own protocol
// logic, so it answers exactly like the real band: acks with the whole state, info, error replies
// for bad frames, and all off when the heartbeat stops. Every tactor's on/off/change is logged to
// a CSV (tactor_log.h) for tests and evaluation; docs/tactor-band.md describes both.
//
// stdout: one JSON line when ready ({"event":"ready","device":...,"link":...}) and one when it
// stops ({"event":"stopped",...}); the log format of every Tentacle process goes to stderr.
// SIGINT/SIGTERM: every tactor that is on is logged off (cause "shutdown"), exit 0.
// Exit codes: 0 stopped by a signal; 1 cannot create the pty or the log, or the pty failed;
// 2 bad command line.
#include <poll.h>
#include <signal.h>
#include <sys/signalfd.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "band_device.h"
#include "tactor_log.h"
#include "tentacle/app/cli.h"
#include "tentacle/app/realtime.h"
#include "tentacle/band/protocol.h"
#include "tentacle/serial/pty.h"
#include "tentacle/serial/serial_port.h"

namespace {

constexpr const char* kProgram = "tentacle-sim-band";
constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;
constexpr int kMaxHeartbeatTimeoutMs = 60'000;

std::uint32_t MonotonicMs() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(now.tv_sec) * 1000u +
                                    static_cast<std::uint64_t>(now.tv_nsec) / 1'000'000u);
}

int Fail(int code, const std::string& message) {
  std::fprintf(stderr, "%s: %s\n", kProgram, message.c_str());
  return code;
}

void PrintJson(const nlohmann::json& line) {
  std::printf("%s\n", line.dump().c_str());
  std::fflush(stdout);
}

// Writes a reply to the pty master; a host that does not read for 100 ms loses it, as on a UART.
void WriteReply(int fd, const char* data, std::size_t size) {
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    pollfd pfd{fd, POLLOUT, 0};
    if (n < 0 && errno == EAGAIN && ::poll(&pfd, 1, 100) > 0) continue;
    spdlog::warn("reply of {} bytes dropped: the host does not read", size);
    return;
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string link = "/tmp/tentacle/band";
  std::string log_path;
  int heartbeat_timeout_ms = tentacle::band::kDefaultHeartbeatTimeoutMs;
  int tactors = 3;
  int rt_priority = 80;  // a hardware stand-in: above every service (docs/realtime.md)
  tentacle::app::Cli cli(kProgram,
                         "A tactor band on a pty: answers the band protocol (docs/tactor-band.md) "
                         "and logs every tactor's on and off times as CSV.");
  tentacle::app::Flags& flags = cli.flags();
  flags.AddString("link", "symlink to create for the pty, the path the driver opens", &link);
  flags.AddString("log",
                  "CSV of tactor events to write (t_s,tactor,event,intensity,cause); "
                  "empty: none",
                  &log_path);
  flags.AddInt("heartbeat-timeout-ms",
               "all tactors off after this long without a valid command, ms (1..60000)",
               &heartbeat_timeout_ms);
  flags.AddInt("tactors", "tactors of the band, 1..8", &tactors);
  // The band's microcontroller answers within a millisecond whatever else the host does: under
  // load the simulated one keeps that timing only when it is scheduled first.
  tentacle::app::AddRealtimeFlag(flags, &rt_priority);
  if (auto code = cli.Parse(argc, argv)) return *code;
  if (const std::string problem = tentacle::app::CheckRealtimePriority(rt_priority);
      !problem.empty()) {
    return Fail(kExitUsage, problem);
  }
  if (tactors < 1 || tactors > static_cast<int>(tentacle::band::kMaxTactors)) {
    return Fail(kExitUsage, "--tactors: " + std::to_string(tactors) + " is not in 1..8");
  }
  if (heartbeat_timeout_ms < 1 || heartbeat_timeout_ms > kMaxHeartbeatTimeoutMs) {
    return Fail(kExitUsage, "--heartbeat-timeout-ms: " + std::to_string(heartbeat_timeout_ms) +
                                " is not in 1..60000");
  }
  if (link.empty()) return Fail(kExitUsage, "--link: a path is needed");

  // SIGINT/SIGTERM arrive on a descriptor in the poll loop: no handler interrupts the band logic,
  // and the shutdown rows are written by the loop itself.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  sigprocmask(SIG_BLOCK, &stop_signals, nullptr);
  const int signal_fd = signalfd(-1, &stop_signals, SFD_CLOEXEC | SFD_NONBLOCK);
  if (signal_fd < 0) return Fail(kExitRuntime, std::string("signalfd: ") + std::strerror(errno));

  tentacle::sim_band::TactorLog log;
  if (!log_path.empty()) {
    const std::string log_error = log.Open(log_path);
    if (!log_error.empty()) return Fail(kExitRuntime, "--log: " + log_error);
  }
  std::unique_ptr<tentacle::serial::Pty> pty;
  try {
    pty = std::make_unique<tentacle::serial::Pty>(link);
  } catch (const tentacle::serial::SerialError& e) {
    return Fail(kExitRuntime, e.what());
  }

  band_device band;
  band_device_init(&band, static_cast<std::uint8_t>(tactors),
                   static_cast<std::uint16_t>(heartbeat_timeout_ms), MonotonicMs());
  const std::size_t count = band.tactors;
  PrintJson({{"event", "ready"},
             {"device", pty->slave_path()},
             {"link", pty->link()},
             {"tactors", tactors},
             {"heartbeat_timeout_ms", heartbeat_timeout_ms},
             {"log", log_path},
             {"start_realtime_s", tentacle::sim_band::RealtimeSeconds()}});
  spdlog::info("band of {} tactors on {} -> {}, heartbeat timeout {} ms", tactors, link,
               pty->slave_path(), heartbeat_timeout_ms);
  tentacle::app::EnterRealtime(rt_priority, "band firmware");

  int stop_signal = 0;
  int exit_code = 0;
  std::uint32_t seen_issues[BAND_ISSUE_COUNT] = {};
  while (stop_signal == 0) {
    const long wait_ms = band_device_ms_until_timeout(&band, MonotonicMs());
    pollfd fds[2] = {{pty->master_fd(), POLLIN, 0}, {signal_fd, POLLIN, 0}};
    const int ready = ::poll(fds, 2, wait_ms < 0 ? -1 : static_cast<int>(wait_ms));
    if (ready < 0 && errno != EINTR) {
      spdlog::error("poll: {}", std::strerror(errno));
      exit_code = kExitRuntime;
      break;
    }
    if (ready > 0 && (fds[1].revents & POLLIN) != 0) {
      signalfd_siginfo info{};
      if (::read(signal_fd, &info, sizeof(info)) == static_cast<ssize_t>(sizeof(info))) {
        stop_signal = static_cast<int>(info.ssi_signo);
      }
    }
    if (ready > 0 && (fds[0].revents & POLLIN) != 0) {
      std::uint8_t buffer[512];
      const ssize_t n = ::read(pty->master_fd(), buffer, sizeof(buffer));
      for (ssize_t i = 0; i < n; ++i) {
        const std::uint32_t now_ms = MonotonicMs();
        std::uint8_t before[BAND_MAX_TACTORS];
        std::memcpy(before, band.intensity, sizeof(before));
        // A lapse that came before this byte is logged as such, then what the byte did.
        if (band_device_tick(&band, now_ms) != 0) {
          log.Update(before, band.intensity, count, "timeout");
          std::memcpy(before, band.intensity, sizeof(before));
        }
        char reply[BAND_FRAME_CAPACITY];
        const std::size_t size =
            band_device_on_byte(&band, buffer[i], now_ms, reply, sizeof(reply));
        // The row before the reply: the log shows a tactor on no later than the host learns it.
        log.Update(before, band.intensity, count, "command");
        if (size > 0) WriteReply(pty->master_fd(), reply, size);
        for (int k = 1; k < BAND_ISSUE_COUNT; ++k) {
          if (band.decoder.issues[k] == seen_issues[k]) continue;
          seen_issues[k] = band.decoder.issues[k];
          const auto issue = static_cast<tentacle::band::Issue>(k);
          if (issue == tentacle::band::Issue::kGarbage) {
            spdlog::debug("garbage between frames");
          } else {
            spdlog::warn("dropped a frame: {}", tentacle::band::IssueName(issue));
          }
        }
      }
    }
    std::uint8_t before[BAND_MAX_TACTORS];
    std::memcpy(before, band.intensity, sizeof(before));
    if (band_device_tick(&band, MonotonicMs()) != 0) {
      log.Update(before, band.intensity, count, "timeout");
      spdlog::warn("heartbeat lapsed after {} ms: all tactors off", heartbeat_timeout_ms);
    }
  }

  std::uint8_t before[BAND_MAX_TACTORS];
  std::memcpy(before, band.intensity, sizeof(before));
  band_device_all_off(&band);
  log.Update(before, band.intensity, count, "shutdown");
  PrintJson({{"event", "stopped"},
             {"signal", stop_signal},
             {"commands", band.commands},
             {"refusals", band.refusals},
             {"timeouts", band.timeouts},
             {"garbage_bytes", band.decoder.garbage_bytes}});
  spdlog::info("stopped by signal {}", stop_signal);
  ::close(signal_fd);
  return exit_code;
}
