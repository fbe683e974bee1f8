// tentacle-demo-commander: a stand-in for tentacle-control that publishes a constant velocity
// command at 1 kHz (default name "control"). It shows that any service can be replaced by a
// process speaking the same topics, and lets tests kill and restart "control" without EMG.
#include <thread>

#include <spdlog/spdlog.h>

#include "tentacle/app/service.h"
#include "tentacle/translate/velocity_command.h"
#include "tentacle/transport/writer.h"

namespace {

struct CommanderOptions {
  double velocity_rad_s = 1.0;
  double rate_hz = 1000.0;
};

class Commander {
 public:
  Commander(tentacle::app::App& app, tentacle::transport::Node& node, const CommanderOptions& o)
      : app_(app), options_(o) {
    writer_ = node.CreateWriter<tentacle::msg::VelocityCommand>(
        tentacle::transport::topic::kVelocityCommand);
    tentacle::translate::VelocityCommand command;
    command.velocity_rad_s = o.velocity_rad_s;
    command.enable = true;
    command.direction = o.velocity_rad_s > 0   ? tentacle::control::Direction::kCoil
                        : o.velocity_rad_s < 0 ? tentacle::control::Direction::kUncoil
                                               : tentacle::control::Direction::kNone;
    tentacle::translate::ToMsg(command, command_);
    spdlog::info("commanding {} rad/s at {} Hz as '{}'", o.velocity_rad_s, o.rate_hz, node.name());
  }

  void Run() {
    const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / options_.rate_hz));
    auto next = std::chrono::steady_clock::now();
    app_.EnterLoopRealtime("command loop");
    while (!app_.StopRequested()) {
      writer_->Write(command_);
      next += period;
      std::this_thread::sleep_until(next);
    }
  }

 private:
  tentacle::app::App& app_;
  const CommanderOptions options_;
  tentacle::msg::VelocityCommand command_;
  std::unique_ptr<tentacle::transport::Writer<tentacle::msg::VelocityCommand>> writer_;
};

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::App app(
      "tentacle-demo-commander",
      "Publishes a constant velocity command (a stand-in for tentacle-control).");
  CommanderOptions o;
  app.flags().AddDouble("velocity", "commanded tentacle velocity, rad/s (> 0 coils)",
                        &o.velocity_rad_s);
  app.flags().AddDouble("rate", "commands per second, Hz", &o.rate_hz);
  app.UseRealtime(65, /*has_loop=*/true);  // as the service it stands in for
  app.set_default_node_name("control");
  return tentacle::app::RunServiceWithoutConfig<Commander>(
      app, argc, argv,
      [&] {
        return o.rate_hz > 0 && o.rate_hz <= 10000
                   ? std::string()
                   : fmt::format("--rate {} is outside (0, 10000]", o.rate_hz);
      },
      o);
}
