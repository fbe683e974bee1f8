// Actuation's safety against a lost controller, with real processes on loopback (domain 66): the
// simulated servos, tentacle-actuation, a stand-in control (tentacle-demo-commander publishing
// the velocity command) and the monitor. Killing control (SIGKILL) must stop the motors within
// one command deadline (20 ms) plus 10 ms, with a busy process beside them (the safety stop must
// hold on a loaded lab computer, not only an idle one), the monitor must show control gone, and
// a restarted control must resume the motion.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "process.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/node.h"

namespace tentacle::testing {
namespace {

using std::chrono::milliseconds;

struct Watch {
  std::mutex mutex;
  float goal = 0.0F;
  float present = 0.0F;  // the servo's present velocity
  float rotation = 0.0F;
  std::uint8_t reason = 0;
  std::int64_t stop_time_ns = 0;  // first MotorState with a zero goal after motion
  std::int64_t move_time_ns = 0;  // newest MotorState with a nonzero goal
  bool moving = false;
};

TEST(ActuationSafety, KillingControlStopsTheMotorsAndRestartResumes) {
  const std::string dir = ::testing::TempDir() + "/actuation_safety";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string link = dir + "/dxl";
  const std::vector<std::string> domain = {"--domain", "66"};
  const auto hogs = StartBusyProcesses(1, 300);
  // Real-time priority for the servos and the bus cycle, as on a rig (where the system allows
  // it): on a loaded machine the simulated servos must still answer within the reply timeout.
  ChildProcess sim(BinPath("tentacle-sim-dynamixel"), {"--link", link, "--log-level", "warn"}, {},
                   dir + "/sim.stderr");
  ASSERT_TRUE(
      sim.WaitForLine([](const std::string& l) { return l.find("ready") != std::string::npos; },
                      milliseconds(10000)));
  std::vector<std::string> act_args = {"--device", link, "--domain", "66"};
  ChildProcess actuation(BinPath("tentacle-actuation"), act_args, {}, dir + "/actuation.stderr");
  ChildProcess monitor(BinPath("tentacle-monitor"),
                       {"--domain", "66", "--json", "--interval-ms", "50", "--log-level", "warn"});

  transport::NodeOptions options;
  options.name = "safety-test";
  options.domain_id = 66;
  options.publish_health = false;
  transport::Node node(options);
  Watch watch;
  auto reader = node.CreateReader<msg::MotorState>(
      transport::topic::kMotorState, [&](const msg::MotorState& m, const transport::ReceiveInfo&) {
        if (m.motor_id() != 1) return;
        std::lock_guard<std::mutex> lock(watch.mutex);
        watch.goal = m.goal_velocity_rad_s();
        watch.present = m.velocity_rad_s();
        watch.rotation = m.rotation_deg();
        watch.reason = m.stop_reason();
        if (m.goal_velocity_rad_s() != 0.0F) {
          watch.moving = true;
          watch.move_time_ns = m.goal_write_time_ns();
          watch.stop_time_ns = 0;
        } else if (watch.moving && watch.stop_time_ns == 0) {
          watch.stop_time_ns = m.goal_write_time_ns();
        }
      });
  auto wait_until = [&](const std::function<bool()>& done, milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!done()) {
      if (std::chrono::steady_clock::now() > end) return false;
      std::this_thread::sleep_for(milliseconds(5));
    }
    return true;
  };
  auto moving_now = [&] {
    std::lock_guard<std::mutex> lock(watch.mutex);
    return watch.goal != 0.0F;
  };

  auto control = std::make_unique<ChildProcess>(
      BinPath("tentacle-demo-commander"),
      std::vector<std::string>{"--domain", "66", "--velocity", "1.0", "--log-level", "warn"});
  ASSERT_TRUE(wait_until(moving_now, milliseconds(20000))) << "the servos never moved";
  // The monitor shows actuation's lifecycle.
  EXPECT_TRUE(monitor
                  .WaitForLine(
                      [](const std::string& line) {
                        auto j = nlohmann::json::parse(line, nullptr, false);
                        if (j.is_discarded()) return false;
                        for (const auto& p : j["processes"]) {
                          if (p["process"] == "actuation" && p.contains("lifecycle") &&
                              p["lifecycle"] == "ACTIVE") {
                            return true;
                          }
                        }
                        return false;
                      },
                      milliseconds(3000))
                  .has_value())
      << "the monitor never showed actuation ACTIVE";
  std::this_thread::sleep_for(milliseconds(300));

  const std::int64_t kill_ns = transport::RealtimeNs();
  ASSERT_TRUE(control->Signal(SIGKILL));
  ASSERT_TRUE(wait_until([&] { return !moving_now(); }, milliseconds(2000)))
      << "the motors kept moving after control died: " << [&] {
           // Whether actuation went on writing nonzero goals or stopped publishing altogether.
           std::lock_guard<std::mutex> lock(watch.mutex);
           return "newest nonzero goal written " +
                  std::to_string(static_cast<double>(watch.move_time_ns - kill_ns) / 1e6) +
                  " ms after the kill, goal " + std::to_string(watch.goal) + ", stop reason " +
                  std::to_string(watch.reason);
         }();
  std::int64_t stop_ns = 0;
  std::uint8_t reason = 0;
  {
    std::lock_guard<std::mutex> lock(watch.mutex);
    stop_ns = watch.stop_time_ns;
    reason = watch.reason;
  }
  const double stop_after_ms = static_cast<double>(stop_ns - kill_ns) / 1e6;
  std::printf("goal zero on the bus %.1f ms after control was killed (reason %u)\n", stop_after_ms,
              reason);
  // The last command left at most 1 ms before the kill; the 20 ms deadline, then the next of
  // the 2 ms bus cycles: within the deadline + 10 ms, busy process or not.
  EXPECT_LE(stop_after_ms, 20.0 + 10.0);
  EXPECT_TRUE(reason == 2 || reason == 3) << "stop reason " << static_cast<int>(reason);

  // The monitor shows control gone.
  auto gone = monitor.WaitForLine(
      [](const std::string& line) {
        auto j = nlohmann::json::parse(line, nullptr, false);
        if (j.is_discarded()) return false;
        for (const auto& p : j["processes"]) {
          if (p["process"] == "control" && p["state"] == "gone") return true;
        }
        return false;
      },
      milliseconds(3000));
  EXPECT_TRUE(gone.has_value()) << "the monitor never showed control gone";

  // A new control resumes the loop.
  control = std::make_unique<ChildProcess>(
      BinPath("tentacle-demo-commander"),
      std::vector<std::string>{"--domain", "66", "--velocity", "1.0", "--log-level", "warn"});
  EXPECT_TRUE(wait_until(moving_now, milliseconds(10000))) << "the loop did not resume";

  // Actuation stalled for longer than the servos' 100 ms bus watchdog (SIGSTOP): the servos stop
  // by themselves and ignore goals until the watchdog is cleared; once actuation runs again it
  // must notice and re-arm it, so the tentacle moves again, not just the goal on the bus.
  auto turning = [&] {
    std::lock_guard<std::mutex> lock(watch.mutex);
    return watch.present > 0.5F;
  };
  ASSERT_TRUE(wait_until(turning, milliseconds(5000))) << "the servo does not turn";
  ASSERT_TRUE(actuation.Signal(SIGSTOP));
  std::this_thread::sleep_for(milliseconds(300));
  ASSERT_TRUE(actuation.Signal(SIGCONT));
  EXPECT_TRUE(sim.WaitForLine(
      [](const std::string& l) { return l.find("\"watchdog\"") != std::string::npos; },
      milliseconds(3000)))
      << "the simulated servo's bus watchdog did not trip";
  const float rotation_after_stall = [&] {
    std::lock_guard<std::mutex> lock(watch.mutex);
    return watch.rotation;
  }();
  EXPECT_TRUE(wait_until(
      [&] {
        std::lock_guard<std::mutex> lock(watch.mutex);
        return watch.present > 0.5F && watch.rotation > rotation_after_stall + 5.0F;
      },
      milliseconds(3000)))
      << "after the watchdog trip the servos never turned again";
  control->Stop();
  EXPECT_EQ(actuation.Stop(), 0);
}

// The simulated servos, tentacle-actuation with `config_text` as its config and a stand-in
// control commanding `velocity`, on domain 66 in a fresh `dir`; and a node to watch them.
struct ServoRig {
  ServoRig(const std::string& name, const std::string& config_text, const std::string& velocity)
      : dir(::testing::TempDir() + "/" + name) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    std::ofstream(dir + "/actuation.txtpb") << config_text << "\n";
    const std::string link = dir + "/dxl";
    sim = std::make_unique<ChildProcess>(
        BinPath("tentacle-sim-dynamixel"),
        std::vector<std::string>{"--link", link, "--log-level", "warn"}, std::vector<std::string>{},
        dir + "/sim.stderr");
    ready =
        sim->WaitForLine([](const std::string& l) { return l.find("ready") != std::string::npos; },
                         milliseconds(10000))
            .has_value();
    actuation = std::make_unique<ChildProcess>(
        BinPath("tentacle-actuation"),
        std::vector<std::string>{"--device", link, "--domain", "66", "--config",
                                 dir + "/actuation.txtpb"},
        std::vector<std::string>{}, dir + "/actuation.stderr");
    control = std::make_unique<ChildProcess>(
        BinPath("tentacle-demo-commander"),
        std::vector<std::string>{"--domain", "66", "--velocity", velocity, "--log-level", "warn"});
    transport::NodeOptions options;
    options.name = name;
    options.domain_id = 66;
    options.publish_health = false;
    node = std::make_unique<transport::Node>(options);
  }
  std::string dir;
  std::unique_ptr<ChildProcess> sim, actuation, control;
  std::unique_ptr<transport::Node> node;
  bool ready = false;
};

// The servos fall silent (the simulator stopped with SIGSTOP, domain 66). A silence shorter than
// bus_fault_after_ms is a run of bus errors and no fault: torque stays on and the tentacle goes on
// moving. A longer one is a FAULT (torque off); when the servos answer again actuation
// reconfigures them and the motion resumes.
TEST(ActuationSafety, ShortServoSilenceIsNoFaultLongOneIs) {
  constexpr double kFaultAfterMs = 100.0;
  ServoRig rig("actuation_silence",
               "bus_fault_after_ms: " + std::to_string(kFaultAfterMs) + " reconnect_period_s: 0.5",
               "1.0");
  ASSERT_TRUE(rig.ready) << "the simulated servos never came up";
  ChildProcess& sim = *rig.sim;
  std::mutex mutex;
  int faults = 0;       // MotorState samples in FAULT
  bool moving = false;  // the newest sample: ACTIVE with a nonzero goal
  auto reader = rig.node->CreateReader<msg::MotorState>(
      transport::topic::kMotorState, [&](const msg::MotorState& m, const transport::ReceiveInfo&) {
        if (m.motor_id() != 1) return;
        std::lock_guard<std::mutex> lock(mutex);
        if (m.lifecycle() == msg::ACTUATOR_FAULT) ++faults;
        moving = m.lifecycle() == msg::ACTUATOR_ACTIVE && m.goal_velocity_rad_s() != 0.0F;
      });
  auto wait_moving = [&](milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < end) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (moving) return true;
      }
      std::this_thread::sleep_for(milliseconds(5));
    }
    return false;
  };
  auto faults_now = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return faults;
  };
  // Stops the servos for about `pause`; returns how long they really were stopped.
  auto silence = [&](milliseconds pause) {
    const auto start = std::chrono::steady_clock::now();
    EXPECT_TRUE(sim.Signal(SIGSTOP));
    std::this_thread::sleep_for(pause);
    EXPECT_TRUE(sim.Signal(SIGCONT));
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
  };
  ASSERT_TRUE(wait_moving(milliseconds(20000))) << "the servos never moved";
  std::this_thread::sleep_for(milliseconds(300));

  // 20 ms of silence: several cycles at 500 Hz fail, more than max_consecutive_bus_errors, but
  // for less than bus_fault_after_ms. A loaded machine may stretch the pause; then it proves
  // nothing and is tried again.
  bool short_pause_seen = false;
  for (int attempt = 0; attempt < 3 && !short_pause_seen; ++attempt) {
    const int before = faults_now();
    const double paused_ms = silence(milliseconds(20));
    std::this_thread::sleep_for(milliseconds(300));
    if (paused_ms > kFaultAfterMs - 20.0) continue;
    short_pause_seen = true;
    std::printf("servos silent %.1f ms: %d FAULT samples\n", paused_ms, faults_now() - before);
    EXPECT_EQ(faults_now(), before) << "a " << paused_ms << " ms silence was taken for a fault";
    EXPECT_TRUE(wait_moving(milliseconds(1000))) << "the tentacle stopped after a short silence";
  }
  EXPECT_TRUE(short_pause_seen) << "the machine never paused the servos for less than "
                                << kFaultAfterMs - 20.0 << " ms";

  // 400 ms of silence: a FAULT, then reconfiguration and the motion again.
  const int before = faults_now();
  const double paused_ms = silence(milliseconds(400));
  std::printf("servos silent %.1f ms\n", paused_ms);
  EXPECT_TRUE(wait_moving(milliseconds(5000))) << "the motion never resumed after the fault";
  EXPECT_GT(faults_now(), before) << "a " << paused_ms << " ms silence was no fault";
  rig.control->Stop();
  EXPECT_EQ(rig.actuation->Stop(), 0);
}

// Coiled into the mechanical stop (actuation's own coiling stop set beyond it, domain 66), the
// coiling servo overloads and shuts down. Actuation reboots it, and the reboot puts its Present
// Position back within one turn: the rotation actuation reports afterwards must still be where
// the tentacle is, not a turn short, or the coiling and extension stops would be off by 360 deg.
TEST(ActuationSafety, RebootAfterAnOverloadKeepsTheRotation) {
  ServoRig rig("actuation_overload", "max_coil_deg: 720 reconnect_period_s: 0.5", "3.0");
  ASSERT_TRUE(rig.ready) << "the simulated servos never came up";
  ChildProcess& sim = *rig.sim;
  std::mutex mutex;
  float before_fault = 0.0F;  // the newest rotation while ACTIVE before the first FAULT
  bool faulted = false;
  std::vector<float> after;  // rotations while ACTIVE after it
  auto reader = rig.node->CreateReader<msg::MotorState>(
      transport::topic::kMotorState, [&](const msg::MotorState& m, const transport::ReceiveInfo&) {
        if (m.motor_id() != 1) return;
        std::lock_guard<std::mutex> lock(mutex);
        if (m.lifecycle() == msg::ACTUATOR_FAULT) faulted = true;
        if (m.lifecycle() != msg::ACTUATOR_ACTIVE) return;
        if (!faulted) {
          before_fault = m.rotation_deg();
        } else {
          after.push_back(m.rotation_deg());
        }
      });
  EXPECT_TRUE(sim.WaitForLine(
      [](const std::string& l) { return l.find("\"shutdown\"") != std::string::npos; },
      milliseconds(20000)))
      << "the servo never overloaded in the stop";
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < end) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (after.size() >= 100) break;
    }
    std::this_thread::sleep_for(milliseconds(10));
  }
  rig.control->Stop();
  EXPECT_EQ(rig.actuation->Stop(), 0);
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_TRUE(faulted) << "actuation never reported the overload as a FAULT";
  ASSERT_GE(after.size(), 100u) << "actuation never came back ACTIVE after the reboot";
  std::printf("rotation %.1f deg before the overload, %.1f deg after the reboot\n",
              static_cast<double>(before_fault), static_cast<double>(after.front()));
  EXPECT_GT(before_fault, 600.0F) << "the tentacle never reached the stop";
  EXPECT_NEAR(after.front(), before_fault, 30.0F)
      << "the reboot moved the reported rotation by about a turn";
}

// tentacle-sensing replaced by another process publishing tentacle/emg/envelope (domain 67): the
// real tentacle-control, with a stored profile, turns it into motion of the simulated servos.
TEST(Replaceability, SensingReplacedByAnotherProcess) {
  const std::string dir = ::testing::TempDir() + "/replace_sensing";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir + "/profiles/t");
  {
    std::ofstream profile(dir + "/profiles/t/channel0.txtpb");
    profile << "user: \"t\" channel: 0 method: MVC rest_level: 3 rest_spread: 0.5 "
               "reference_level: 100 reference_activation: 1\n";
    std::ofstream config(dir + "/control.txtpb");
    config << "profile_dir: \"" << dir << "/profiles\" user: \"t\"\n";
  }
  const std::string link = dir + "/dxl";
  ChildProcess sim(BinPath("tentacle-sim-dynamixel"), {"--link", link, "--log-level", "warn"}, {},
                   dir + "/sim.stderr");
  ASSERT_TRUE(
      sim.WaitForLine([](const std::string& l) { return l.find("ready") != std::string::npos; },
                      milliseconds(10000)));
  ChildProcess actuation(BinPath("tentacle-actuation"), {"--device", link, "--domain", "67"}, {},
                         dir + "/actuation.stderr");
  ChildProcess control(BinPath("tentacle-control"),
                       {"--domain", "67", "--config", dir + "/control.txtpb"}, {},
                       dir + "/control.stderr");
  ChildProcess replacement(BinPath("tentacle-demo-envelope"),
                           {"--domain", "67", "--rest", "3", "--level", "70", "--start-s", "3"}, {},
                           dir + "/envelope.stderr");
  transport::NodeOptions options;
  options.name = "replace-test";
  options.domain_id = 67;
  options.publish_health = false;
  transport::Node node(options);
  std::atomic<float> goal{0.0F};
  std::atomic<float> rotation{0.0F};
  auto reader = node.CreateReader<msg::MotorState>(
      transport::topic::kMotorState, [&](const msg::MotorState& m, const transport::ReceiveInfo&) {
        if (m.motor_id() != 1) return;
        goal = m.goal_velocity_rad_s();
        rotation = m.rotation_deg();
      });
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (goal.load() <= 0.0F && std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(milliseconds(10));
  }
  EXPECT_GT(goal.load(), 0.0F) << "the replacement's envelope never moved the tentacle";
  std::this_thread::sleep_for(milliseconds(500));
  EXPECT_GT(rotation.load(), 5.0F);
  replacement.Stop();
  control.Stop();
  EXPECT_EQ(actuation.Stop(), 0);
}

}  // namespace
}  // namespace tentacle::testing
