// tentacle-sim-dynamixel: two simulated XM430-W210-R (IDs 1 and 2) on a pseudo-terminal, for the
// real driver (libs/dynamixel) to talk to exactly as to /dev/ttyUSB0. Bytes from the host are cut
// into frames, answered by libs/dynamixel_sim and paced as the wire would carry them at --baud
// (10 bits per byte, the instruction's own transfer, each servo's Return Delay Time, one reply
// after the other). Behind the servos runs libs/plant at 1 kHz of wall time. Events go to stdout
// as JSON lines (ready, contact, release, watchdog, shutdown) with t_ns on the steady clock
// (CLOCK_MONOTONIC, shared by every process on the machine), and to the log on stderr.
#include <signal.h>
#include <sys/prctl.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <string>

#include <spdlog/spdlog.h>

#include "scenario_plant.h"
#include "simulated_bus.h"
#include "tentacle/app/cli.h"
#include "tentacle/app/realtime.h"
#include "tentacle/config/scenario.pb.h"
#include "tentacle/config/text_config.h"
#include "tentacle/dynamixel/control_table.h"
#include "tentacle/plant/plant.h"
#include "tentacle/serial/pty.h"
#include "tentacle/serial/serial_port.h"

namespace tentacle::sim_dynamixel {
namespace {

namespace xm = dynamixel::xm430;

int Main(int argc, char** argv) {
  std::string link;
  std::string scenario_path;
  int baud = 1'000'000;
  int firmware = 46;
  int seed = 0;
  int rt_priority = 80;  // a hardware stand-in: above every service (docs/realtime.md)
  app::Cli cli("tentacle-sim-dynamixel",
               "Two simulated Dynamixel XM430-W210-R (IDs 1, 2) on a pseudo-terminal, with the "
               "tentacle,\nits cables and an object behind them. Events are JSON lines on stdout.");
  app::Flags& flags = cli.flags();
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
  if (auto code = cli.Parse(argc, argv)) return *code;
  if (xm::CodeOfBaud(baud) < 0) {
    return cli.UsageError("--baud: " + std::to_string(baud) +
                          " is not a rate of the XM430 (9600, 57600, 115200, 1000000, 2000000, "
                          "3000000, 4000000, 4500000)");
  }
  if (seed < 0) {
    return cli.UsageError("--seed: " + std::to_string(seed) +
                          " is negative (0 keeps the scenario's)");
  }
  if (const std::string problem = app::CheckRealtimePriority(rt_priority); !problem.empty()) {
    return cli.UsageError(problem);
  }
  if (firmware < 0 || firmware > 255) {
    return cli.UsageError("--firmware: " + std::to_string(firmware) + " is not in 0..255");
  }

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
