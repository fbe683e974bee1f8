// tentacle-sim-dynamixel: two simulated XM430-W210-R (IDs 1 and 2) on a pseudo-terminal, for the
// real driver (libs/dynamixel) to talk to exactly as to /dev/ttyUSB0. Bytes from the host are cut
// into frames, answered by libs/dynamixel_sim and paced as the wire would carry them at --baud
// (10 bits per byte, the instruction's own transfer, each servo's Return Delay Time, one reply
// after the other). Behind the servos runs libs/plant at 1 kHz of wall time. Events go to stdout
// as JSON lines (ready, contact, release, watchdog, shutdown) with t_ns on the steady clock
// (CLOCK_MONOTONIC, shared by every process on the machine), and to the log on stderr.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <chrono>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <string>

#include <spdlog/spdlog.h>

#include "scenario_plant.h"
#include "tentacle/app/app.h"
#include "tentacle/app/realtime.h"
#include "tentacle/config/scenario.pb.h"
#include "tentacle/config/text_config.h"
#include "tentacle/dynamixel/control_table.h"
#include "tentacle/dynamixel_sim/endpoint.h"
#include "tentacle/geometry/design.h"
#include "tentacle/geometry/shape.h"
#include "tentacle/plant/plant.h"
#include "tentacle/serial/pty.h"
#include "tentacle/serial/serial_port.h"

namespace tentacle::sim_dynamixel {
namespace {

namespace xm = dynamixel::xm430;

constexpr std::int64_t kStepNs = 1'000'000;  // plant and firmware at 1 kHz
constexpr double kStepS = 1e-3;
// Behind by more than this (the process was not scheduled), the plant skips ahead instead of
// catching up, so a stall of the machine is not replayed as a burst.
constexpr std::int64_t kMaxCatchUpNs = 200'000'000;
// Waits shorter than this are spun: the kernel's wake-up latency would otherwise dominate the
// pacing at 4 Mbit/s.
constexpr std::int64_t kSpinNs = 150'000;
constexpr std::size_t kQueueSize = 64;

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

class SimulatedBus {
 public:
  SimulatedBus(serial::Pty& pty, const plant::PlantParams& params, int baud, std::uint8_t firmware)
      : pty_(pty), plant_(params), fallback_baud_(baud) {
    const auto code = static_cast<std::uint8_t>(xm::CodeOfBaud(baud));
    servos_[0] = dynamixel_sim::Servo({1, firmware, code, 0});
    servos_[1] = dynamixel_sim::Servo({2, firmware, code, 0});
    start_ns_ = NowNs();
  }

  void Run(int signal_fd) {
    pollfd fds[2] = {{pty_.master_fd(), POLLIN, 0}, {signal_fd, POLLIN, 0}};
    while (true) {
      // Instructions already waiting count before the plant catches up: after this process was
      // not scheduled for a while they arrived during the gap, and the watchdog must see them.
      if (PollOnce(fds[0])) ReadHost(NowNs());
      std::int64_t now = NowNs();
      StepTo(now);
      FlushDue(now);
      std::int64_t deadline = start_ns_ + sim_ns_ + kStepNs;
      const bool reply_due_first = queue_count_ > 0 && queue_[queue_head_].due_ns < deadline;
      if (reply_due_first) deadline = queue_[queue_head_].due_ns;
      now = NowNs();
      const std::int64_t wait = deadline - now;
      if (reply_due_first && wait <= kSpinNs) {
        // A reply is due within the kernel's wake-up latency: spin for it (only for replies, so
        // the 1 kHz plant steps never spin).
        while (NowNs() < deadline && !PollOnce(fds[0])) {
        }
        if (PollOnce(fds[0])) ReadHost(NowNs());
        continue;
      }
      if (wait <= 0) continue;
      const std::int64_t sleep = reply_due_first ? wait - kSpinNs / 2 : wait;
      timespec timeout{static_cast<time_t>(sleep / 1'000'000'000),
                       static_cast<long>(sleep % 1'000'000'000)};
      const int ready = ppoll(fds, 2, &timeout, nullptr);
      if (ready < 0 && errno != EINTR) {
        spdlog::error("ppoll: {}", std::strerror(errno));
        return;
      }
      if (ready > 0 && (fds[1].revents & POLLIN) != 0) {
        signalfd_siginfo info{};
        if (::read(signal_fd, &info, sizeof(info)) > 0) {
          spdlog::info("signal {}: stopping", info.ssi_signo);
        }
        return;
      }
      if (ready > 0 && (fds[0].revents & POLLIN) != 0) ReadHost(NowNs());
    }
  }

 private:
  struct Pending {
    std::int64_t due_ns = 0;
    dynamixel::PacketBuffer packet;
  };

  static bool PollOnce(pollfd fd) {
    timespec zero{0, 0};
    return ppoll(&fd, 1, &zero, nullptr) > 0 && (fd.revents & POLLIN) != 0;
  }

  int Baud() const {
    const int baud = servos_[0].baud();
    return baud > 0 ? baud : fallback_baud_;
  }

  void StepTo(std::int64_t now) {
    if (now - (start_ns_ + sim_ns_) > kMaxCatchUpNs) {
      const std::int64_t skipped = now - (start_ns_ + sim_ns_) - kStepNs;
      spdlog::warn("simulation {} ms behind the clock: skipping ahead", skipped / 1'000'000);
      sim_ns_ += skipped - skipped % kStepNs;
    }
    while (start_ns_ + sim_ns_ + kStepNs <= now) Step();
  }

  void Step() {
    std::array<plant::MotorInput, plant::Plant::kMotors> inputs{};
    for (std::size_t i = 0; i < servos_.size(); ++i) inputs[i] = servos_[i].MotorCommand();
    plant_.Step(inputs, kStepS);
    sim_ns_ += kStepNs;
    const std::int64_t t_ns = start_ns_ + sim_ns_;
    for (std::size_t i = 0; i < servos_.size(); ++i) {
      servos_[i].Tick(plant_.motor(static_cast<int>(i)), plant_.supply_voltage_v(), kStepS, t_ns);
      if (servos_[i].watchdog_tripped()) {
        std::printf("{\"event\":\"watchdog\",\"id\":%u,\"t_ns\":%" PRId64 "}\n", servos_[i].id(),
                    t_ns);
        std::fflush(stdout);
        spdlog::warn("ID {}: bus watchdog tripped, motor stopped", servos_[i].id());
      }
      if (servos_[i].shut_down()) {
        std::printf("{\"event\":\"shutdown\",\"id\":%u,\"hardware_error\":%u,\"t_ns\":%" PRId64
                    "}\n",
                    servos_[i].id(), servos_[i].hardware_error(), t_ns);
        std::fflush(stdout);
        spdlog::warn("ID {}: shutdown, Hardware Error Status 0x{:02X}", servos_[i].id(),
                     servos_[i].hardware_error());
      }
    }
    const auto& tentacle = plant_.tentacle();
    if (plant_.contact_began() || plant_.contact_ended()) {
      const char* what = plant_.contact_began() ? "contact" : "release";
      // Where the tip is, from the shape model of docs/geometry.md (rare: only at these events).
      const geometry::ShapeSummary shape = shape_.Summarize(tentacle.coil_deg);
      std::printf("{\"event\":\"%s\",\"t_ns\":%" PRId64
                  ",\"sim_t_s\":%.3f,\"motor_deg\":%.2f,\"turn_deg\":%.1f,"
                  "\"tip_mm\":[%.1f,%.1f],\"mass_g\":%.1f}\n",
                  what, t_ns, plant_.time_s(), tentacle.coil_deg, shape.total_turn_deg,
                  shape.tip_mm.x(), shape.tip_mm.y(), plant_.params().object.mass_g);
      std::fflush(stdout);
      spdlog::info(
          "{} with the object at {:.1f} deg of coiling (turn {:.0f} deg, tip at "
          "({:.0f}, {:.0f}) mm, t = {:.3f} s)",
          what, tentacle.coil_deg, shape.total_turn_deg, shape.tip_mm.x(), shape.tip_mm.y(),
          plant_.time_s());
    }
  }

  void ReadHost(std::int64_t now) {
    std::uint8_t chunk[4096];
    while (true) {
      const ssize_t n = ::read(pty_.master_fd(), chunk, sizeof(chunk));
      if (n <= 0) return;  // EAGAIN: all read (the kept-open slave means no hang-up here)
      std::size_t offset = 0;
      while (offset < static_cast<std::size_t>(n)) {
        offset += reader_.Feed(chunk + offset, static_cast<std::size_t>(n) - offset);
        dynamixel_sim::Frame frame;
        while (reader_.Next(frame, packet_)) Process(frame, now);
      }
    }
  }

  void Process(const dynamixel_sim::Frame& frame, std::int64_t now) {
    const std::int64_t byte_ns = 10'000'000'000LL / Baud();
    // The host wrote the whole frame at once; on the wire it arrives byte by byte, after
    // whatever was still on the bus.
    const std::int64_t end_of_instruction =
        std::max(now, wire_free_ns_) + static_cast<std::int64_t>(frame.wire_bytes) * byte_ns;
    // The control table is at most one plant step (1 ms) old here, as the loop steps before it
    // sleeps; not stepping now keeps a late-read instruction from being judged after the gap.
    const std::size_t count = frame.kind == dynamixel_sim::Frame::Kind::kPacket
                                  ? endpoint_.Handle(packet_, now)
                                  : endpoint_.HandleBadCrc(frame.id);
    if (frame.kind == dynamixel_sim::Frame::Kind::kBadCrc) {
      spdlog::debug("frame for ID {} with a bad CRC ({} bytes)", frame.id, frame.wire_bytes);
    } else if (packet_.instruction == static_cast<std::uint8_t>(dynamixel::Instruction::kReboot)) {
      spdlog::info("ID {}: reboot", packet_.id);
    }
    std::int64_t t = end_of_instruction;
    for (std::size_t i = 0; i < count; ++i) {
      const auto& reply = endpoint_.reply(i);
      // Each servo waits its Return Delay Time after the bus went quiet, then sends.
      t += reply.return_delay_ns + static_cast<std::int64_t>(reply.packet.size) * byte_ns;
      Enqueue(t, reply.packet);
    }
    wire_free_ns_ = t;
  }

  void Enqueue(std::int64_t due_ns, const dynamixel::PacketBuffer& packet) {
    if (queue_count_ == kQueueSize) {
      ++dropped_;
      spdlog::warn("reply queue full: a status packet was dropped ({} so far)", dropped_);
      return;
    }
    Pending& slot = queue_[(queue_head_ + queue_count_) % kQueueSize];
    slot.due_ns = due_ns;
    slot.packet.size = packet.size;
    std::memcpy(slot.packet.bytes.data(), packet.bytes.data(), packet.size);
    ++queue_count_;
  }

  void FlushDue(std::int64_t now) {
    while (queue_count_ > 0 && queue_[queue_head_].due_ns <= now) {
      const Pending& slot = queue_[queue_head_];
      const ssize_t n = ::write(pty_.master_fd(), slot.packet.data(), slot.packet.size);
      if (n != static_cast<ssize_t>(slot.packet.size)) {
        ++dropped_;
        spdlog::debug("host not reading: status packet dropped");
      }
      queue_head_ = (queue_head_ + 1) % kQueueSize;
      --queue_count_;
    }
  }

  serial::Pty& pty_;
  plant::Plant plant_;
  geometry::ShapeModel shape_{geometry::ComputeDesign(geometry::DesignParams{})};
  std::array<dynamixel_sim::Servo, 2> servos_{dynamixel_sim::Servo({1}), dynamixel_sim::Servo({2})};
  std::array<dynamixel_sim::Servo*, 2> servo_ptrs_{&servos_[0], &servos_[1]};
  dynamixel_sim::Endpoint endpoint_{servo_ptrs_.data(), servo_ptrs_.size()};
  dynamixel_sim::FrameReader reader_;
  dynamixel::Packet packet_;
  int fallback_baud_;
  std::int64_t start_ns_ = 0;
  std::int64_t sim_ns_ = 0;
  std::int64_t wire_free_ns_ = 0;
  std::array<Pending, kQueueSize> queue_{};
  std::size_t queue_head_ = 0;
  std::size_t queue_count_ = 0;
  std::uint64_t dropped_ = 0;
};

int Main(int argc, char** argv) {
  const char* kProgram = "tentacle-sim-dynamixel";
  std::string link;
  std::string scenario_path;
  std::string log_level = "info";
  int baud = 1'000'000;
  int firmware = 46;
  int seed = 0;
  int rt_priority = 80;  // a hardware stand-in: above every service (docs/realtime.md)
  bool help = false;
  app::Flags flags;
  flags.AddString("link", "create this symlink to the pty (e.g. /tmp/tentacle/dxl)", &link);
  flags.AddInt("baud", "simulated bus speed, bit/s (an XM430 rate: 9600 .. 4500000)", &baud);
  flags.AddString("scenario", "tentacle.config.Scenario text file (object, motor, seed)",
                  &scenario_path);
  flags.AddInt("firmware", "firmware version the servos report (Fast Sync Read needs >= 45)",
               &firmware);
  flags.AddInt("seed", "seed of the plant's current noise, replacing the scenario's (0: keep it)",
               &seed);
  // Servos answer within their Return Delay Time whatever else the machine does: under load the
  // simulated ones keep that timing only when they are scheduled first.
  app::AddRealtimeFlag(flags, &rt_priority);
  flags.AddString("log-level", "trace | debug | info | warn | error | off", &log_level);
  flags.AddBool("help", "print this help and exit", &help);
  const std::string error = flags.Parse(argc, argv);
  if (!error.empty()) {
    std::fprintf(stderr, "%s: %s\n", kProgram, error.c_str());
    return 2;
  }
  if (help) {
    std::printf("%s",
                flags
                    .Usage(kProgram,
                           "Two simulated Dynamixel XM430-W210-R (IDs 1, 2) on a pseudo-terminal, "
                           "with the tentacle,\nits cables and an object behind them. Events are "
                           "JSON lines on stdout.")
                    .c_str());
    return 0;
  }
  if (xm::CodeOfBaud(baud) < 0) {
    std::fprintf(stderr,
                 "%s: --baud: %d is not a rate of the XM430 (9600, 57600, 115200, "
                 "1000000, 2000000, 3000000, 4000000, 4500000)\n",
                 kProgram, baud);
    return 2;
  }
  if (seed < 0) {
    std::fprintf(stderr, "%s: --seed: %d is negative (0 keeps the scenario's)\n", kProgram, seed);
    return 2;
  }
  if (const std::string problem = app::CheckRealtimePriority(rt_priority); !problem.empty()) {
    std::fprintf(stderr, "%s: %s\n", kProgram, problem.c_str());
    return 2;
  }
  if (firmware < 0 || firmware > 255) {
    std::fprintf(stderr, "%s: --firmware: %d is not in 0..255\n", kProgram, firmware);
    return 2;
  }
  if (spdlog::level::from_str(log_level) == spdlog::level::off && log_level != "off") {
    std::fprintf(stderr, "%s: --log-level: '%s' is not a log level\n", kProgram, log_level.c_str());
    return 2;
  }
  app::InitLogging("sim-dynamixel", log_level);

  config::Scenario scenario;
  if (!scenario_path.empty()) {
    try {
      config::LoadTextFile(scenario_path, scenario);
    } catch (const config::ConfigError& e) {
      spdlog::error("{}", e.what());
      return 1;
    }
  }
  if (seed > 0) scenario.set_seed(static_cast<std::uint64_t>(seed));
  if (const std::string bad = ValidateForPlant(scenario); !bad.empty()) {
    spdlog::error("{}: {}", scenario_path.empty() ? "defaults" : scenario_path, bad);
    return 1;
  }
  const plant::PlantParams params = PlantParamsFromScenario(scenario);

  // Signals arrive through a descriptor in the poll set, so the loop never runs a handler.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  sigprocmask(SIG_BLOCK, &signals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);
  const int signal_fd = signalfd(-1, &signals, SFD_CLOEXEC);
  if (signal_fd < 0) {
    spdlog::error("signalfd: {}", std::strerror(errno));
    return 1;
  }
  // Wake-ups within a microsecond of the pacing deadlines.
  prctl(PR_SET_TIMERSLACK, 1000UL, 0, 0, 0);

  try {
    serial::Pty pty(link);
    SimulatedBus bus(pty, params, baud, static_cast<std::uint8_t>(firmware));
    spdlog::info("XM430-W210-R IDs 1 and 2 (firmware {}) on {} at {} bit/s; object: {}", firmware,
                 pty.device_path(), baud,
                 params.object.present
                     ? fmt::format("{:.0f} g, {:.0f} mm at {:.0f} deg", params.object.mass_g,
                                   params.object.diameter_mm, params.object.contact_motor_deg)
                     : std::string("none"));
    std::printf(
        "{\"event\":\"ready\",\"device\":\"%s\",\"link\":\"%s\",\"baud\":%d,"
        "\"ids\":[1,2],\"t_ns\":%" PRId64 "}\n",
        pty.slave_path().c_str(), pty.link().c_str(), baud, NowNs());
    std::fflush(stdout);
    app::EnterRealtime(rt_priority, "servo bus");
    bus.Run(signal_fd);
  } catch (const serial::SerialError& e) {
    spdlog::error("{}", e.what());
    ::close(signal_fd);
    return 1;
  }
  ::close(signal_fd);
  return 0;
}

}  // namespace
}  // namespace tentacle::sim_dynamixel

int main(int argc, char** argv) { return tentacle::sim_dynamixel::Main(argc, argv); }
