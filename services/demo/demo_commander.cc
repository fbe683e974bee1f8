// tentacle-demo-commander: a stand-in for tentacle-control that publishes a constant velocity
// command at 1 kHz (default name "control"). It shows that any service can be replaced by a
// process speaking the same topics, and lets tests kill and restart "control" without EMG.
#include <thread>

#include <spdlog/spdlog.h>

#include "tentacle/app/app.h"
#include "tentacle/transport/writer.h"

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-demo-commander",
                         "Publishes a constant velocity command (a stand-in for tentacle-control).");
  double velocity_rad_s = 1.0;
  double rate_hz = 1000.0;
  app.flags().AddDouble("velocity", "commanded tentacle velocity, rad/s (> 0 coils)",
                        &velocity_rad_s);
  app.flags().AddDouble("rate", "commands per second, Hz", &rate_hz);
  app.UseRealtime(65, /*has_loop=*/true);  // as the service it stands in for
  if (auto code = app.Parse(argc, argv)) return *code;
  if (!(rate_hz > 0 && rate_hz <= 10000)) {
    spdlog::error("--rate {} is outside (0, 10000]", rate_hz);
    return 2;
  }
  try {
    auto options = app.NodeOptions();
    if (options.name == "demo-commander") options.name = "control";
    tentacle::transport::Node node(options);
    auto writer = node.CreateWriter<tentacle::msg::VelocityCommand>(
        tentacle::transport::topic::kVelocityCommand);
    tentacle::msg::VelocityCommand command;
    command.velocity_rad_s(static_cast<float>(velocity_rad_s));
    command.enable(true);
    command.direction(velocity_rad_s > 0   ? tentacle::msg::DIRECTION_COIL
                      : velocity_rad_s < 0 ? tentacle::msg::DIRECTION_UNCOIL
                                           : tentacle::msg::DIRECTION_NONE);
    spdlog::info("commanding {} rad/s at {} Hz as '{}'", velocity_rad_s, rate_hz, node.name());
    const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(1e9 / rate_hz));
    auto next = std::chrono::steady_clock::now();
    app.EnterLoopRealtime("command loop");
    while (!app.StopRequested()) {
      writer->Write(command);
      next += period;
      std::this_thread::sleep_until(next);
    }
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return 1;
  }
  return 0;
}
