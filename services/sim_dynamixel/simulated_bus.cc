// The simulated servo bus: instructions from the pty cut into frames, answered by
// libs/dynamixel_sim and paced as the wire would carry them, the plant stepped at 1 kHz of wall
// time behind the servos, and their events as JSON lines on stdout.
#include "simulated_bus.h"

#include <poll.h>
#include <unistd.h>

#include <sys/signalfd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include <spdlog/spdlog.h>

#include "tentacle/dynamixel/control_table.h"
#include "tentacle/dynamixel_sim/endpoint.h"
#include "tentacle/geometry/design.h"
#include "tentacle/geometry/shape.h"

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

}  // namespace

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

class SimulatedBus::Impl {
 public:
  Impl(serial::Pty& pty, const plant::PlantParams& params, int baud, std::uint8_t firmware)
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
        PrintStopped();
        return;
      }
      if (ready > 0 && (fds[0].revents & POLLIN) != 0) ReadHost(NowNs());
    }
  }

 private:
  // On SIGINT/SIGTERM, one JSON line of what each motor did since the start.
  void PrintStopped() {
    std::printf("{\"event\":\"stopped\",\"motors\":[");
    for (std::size_t i = 0; i < servos_.size(); ++i) {
      std::printf(
          "%s{\"id\":%u,\"position_deg\":%.2f,\"max_travel_deg\":%.2f,"
          "\"max_goal_rad_s\":%.3f}",
          i == 0 ? "" : ",", servos_[i].id(),
          plant_.motor(static_cast<int>(i)).position_rad * 180.0 / M_PI, moved_[i].max_travel_deg,
          moved_[i].max_goal_rad_s);
    }
    std::printf("],\"garbage_bytes\":%" PRIu64 ",\"bad_crc_frames\":%" PRIu64
                ",\"replies_dropped\":%" PRIu64 ",\"t_ns\":%" PRId64 "}\n",
                static_cast<std::uint64_t>(reader_.garbage_bytes()),
                static_cast<std::uint64_t>(reader_.bad_crc_frames()), dropped_,
                start_ns_ + sim_ns_);
    std::fflush(stdout);
  }

  struct Moved {
    bool started = false;
    double start_deg = 0.0, max_travel_deg = 0.0, max_goal_rad_s = 0.0;
  };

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
      // What the motors did, for the stopped event: the farthest from where they started and the
      // fastest goal they were driven at.
      const double deg = plant_.motor(static_cast<int>(i)).position_rad * 180.0 / M_PI;
      if (!moved_[i].started) moved_[i] = {true, deg, 0.0, 0.0};
      moved_[i].max_travel_deg =
          std::max(moved_[i].max_travel_deg, std::abs(deg - moved_[i].start_deg));
      if (inputs[i].torque_enabled) {
        moved_[i].max_goal_rad_s =
            std::max(moved_[i].max_goal_rad_s, std::abs(inputs[i].velocity_target_rad_s));
      }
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
  std::array<Moved, 2> moved_{};
};

SimulatedBus::SimulatedBus(serial::Pty& pty, const plant::PlantParams& params, int baud,
                           std::uint8_t firmware)
    : impl_(std::make_unique<Impl>(pty, params, baud, firmware)) {}

SimulatedBus::~SimulatedBus() = default;

void SimulatedBus::Run(int signal_fd) { impl_->Run(signal_fd); }

}  // namespace tentacle::sim_dynamixel
