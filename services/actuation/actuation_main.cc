// tentacle-actuation: drives the two cable servos in velocity mode (one cable reels in while the
// other pays out) from tentacle-control's velocity command, and publishes the motor state every
// bus cycle. A thin shell: config -> node -> the Actuator (libs/actuation: lifecycle, safety,
// frames) over the XM430 pair (libs/dynamixel), stepped by a SCHED_FIFO loop that wakes at every
// slot and at every fresh command. Torque off on shutdown; the servos' own bus watchdog stops
// them if this process dies.
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>

#include "actuation_config.h"
#include "tentacle/app/realtime.h"
#include "tentacle/app/service.h"
#include "tentacle/translate/motor_state.h"
#include "tentacle/translate/velocity_command.h"
#include "tentacle/transport/clock.h"
#include "tentacle/transport/writer.h"

namespace {

namespace actuation = tentacle::actuation;
namespace transport = tentacle::transport;
using tentacle::config::ActuationServiceConfig;

// The servo pair's serial port gets the low-latency setting before each open.
actuation::PlainConfigs Plain(const ActuationServiceConfig& config, const std::string& path) {
  auto out = actuation::ToPlainConfigs(
      config, transport::QosFor(transport::topic::kVelocityCommand).deadline_ms / 1e3, path);
  out.servos.prepare_device = tentacle::app::LowerSerialLatency;
  return out;
}

class SystemClock : public actuation::Clock {
 public:
  std::int64_t MonotonicNs() const override { return transport::MonotonicNs(); }
  std::int64_t RealtimeNs() const override { return transport::RealtimeNs(); }
};

// The newest command, left by the reader's thread for the bus loop, which it wakes.
struct Mailbox {
  std::mutex mutex;
  std::condition_variable arrived;
  actuation::ActuatorInput input;
};

void Loop(tentacle::app::App& app, transport::Node& node, actuation::Actuator& actuator) {
  auto writer = node.CreateWriter<tentacle::msg::MotorState>(transport::topic::kMotorState);
  Mailbox mailbox;
  auto reader = node.CreateReader<tentacle::msg::VelocityCommand>(
      transport::topic::kVelocityCommand,
      [&](const tentacle::msg::VelocityCommand& command, const transport::ReceiveInfo&) {
        const double received_s = static_cast<double>(transport::MonotonicNs()) / 1e9;
        {
          std::lock_guard<std::mutex> lock(mailbox.mutex);
          mailbox.input.command = tentacle::translate::ToGateCommand(command, received_s);
          ++mailbox.input.command_count;
        }
        mailbox.arrived.notify_one();
      });
  transport::LatencyMetric& bus_metric = node.Metric("emg_to_bus");
  transport::LatencyMetric& cycle_metric = node.Metric("bus_cycle");
  tentacle::msg::MotorState sample;
  auto publish = [&](const actuation::StepOutput& out) {
    if (!out.publish) return;
    for (const actuation::MotorSample& s : out.samples) {
      tentacle::translate::ToMsg(s, sample);
      writer->Write(sample, out.origin_time_ns);
    }
  };
  // The lifecycle in the health samples (the monitor shows it), on every change.
  std::optional<actuation::Lifecycle> reported;
  auto report_lifecycle = [&] {
    if (reported == actuator.lifecycle()) return;
    reported = actuator.lifecycle();
    node.SetLifecycle(actuation::LifecycleName(*reported));
  };

  app.EnterLoopRealtime("bus cycle");
  while (!app.StopRequested()) {
    report_lifecycle();
    actuation::ActuatorInput input;
    {
      std::lock_guard<std::mutex> lock(mailbox.mutex);
      input = mailbox.input;
    }
    input.control_alive = reader->alive_writers() > 0;
    const actuation::StepOutput& out = actuator.Step(input);
    publish(out);
    if (out.emg_to_bus_us >= 0) bus_metric.Record(out.emg_to_bus_us);
    if (out.cycle_us >= 0) cycle_metric.Record(out.cycle_us);
    const std::chrono::steady_clock::time_point next{std::chrono::nanoseconds(out.next_step_ns)};
    if (!out.wake_on_command) {  // waiting to reconnect
      app.WaitFor(next - std::chrono::steady_clock::now());
      continue;
    }
    // Until the slot or a command newer than the one the actuator took, whichever comes first.
    std::unique_lock<std::mutex> lock(mailbox.mutex);
    mailbox.arrived.wait_until(
        lock, next, [&] { return mailbox.input.command_count != actuator.taken_command_count(); });
  }
  publish(actuator.Shutdown());
  report_lifecycle();
}

// The XM430 pair and the Actuator over it, run by Loop.
class ActuationService {
 public:
  ActuationService(tentacle::app::App& app, const ActuationServiceConfig& config,
                   transport::Node& node)
      : app_(app),
        node_(node),
        configs_(Plain(config, app.config_path())),
        servos_(configs_.servos),
        actuator_(configs_.actuator, servos_, clock_) {}

  void Run() { Loop(app_, node_, actuator_); }

 private:
  tentacle::app::App& app_;
  transport::Node& node_;
  actuation::PlainConfigs configs_;
  tentacle::dynamixel::Xm430ServoPair servos_;
  SystemClock clock_;
  actuation::Actuator actuator_;
};

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-actuation",
                         "Drives the two cable servos in velocity mode from the velocity command.");
  std::string device;
  app.flags().AddString("device", "serial port of the device (overrides the config's device)",
                        &device);
  app.UseRealtime(70, /*has_loop=*/true);  // docs/realtime.md
  return tentacle::app::RunService<ActuationService, ActuationServiceConfig>(
      app, argc, argv, [&](ActuationServiceConfig& config) {
        if (!device.empty()) config.set_device(device);
        Plain(config, app.config_path());
      });
}
