// tentacle-bench-bus: how many bus cycles per second the real driver sustains against the
// simulator. One cycle is exactly Xm430Pair::Cycle: a Sync Write of both goal velocities and a
// Sync Read (or Fast Sync Read) of current, velocity and position from both servos. For each
// baud rate and Return Delay Time it starts tentacle-sim-dynamixel on its own pty, configures
// the pair through the driver, runs warm-up cycles, then times every cycle: cycles per second
// sustained, mean, p50, p99 and the worst cycle, against the bytes' own time on the wire.
#include <stdlib.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tentacle/app/cli.h"
#include "tentacle/dynamixel/bus.h"
#include "tentacle/dynamixel/control_table.h"
#include "tentacle/dynamixel/xm430_driver.h"
#include "tentacle/process/child.h"
#include "tentacle/serial/serial_port.h"

namespace tentacle::sim_dynamixel {
namespace {

using Clock = std::chrono::steady_clock;

// Bytes of one cycle on the wire: Sync Write (2 x 4 bytes) 24, Sync Read of 10 bytes from 2 IDs
// 16, two status packets of 10 bytes 21 each (Fast Sync Read: one reply of 8 + 2 x 14 = 36).
constexpr int kCycleBytesSync = 24 + 16 + 2 * 21;
constexpr int kCycleBytesFast = 24 + 16 + 36;

struct Row {
  int baud = 0;
  int return_delay = 0;
  bool fast = false;
  int cycles = 0;
  int errors = 0;
  double cycles_per_s = 0.0;
  double mean_us = 0.0;
  double p50_us = 0.0;
  double p99_us = 0.0;
  double max_us = 0.0;
  double wire_us = 0.0;
};

std::vector<int> ParseList(const std::string& text) {
  std::vector<int> values;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) values.push_back(std::stoi(item));
  return values;
}

// The simulator on its own pty for one configuration; stopped (SIGTERM, then SIGKILL) and reaped
// when the configuration is measured.
class Simulator {
 public:
  Simulator(const std::string& binary, const std::string& link, int baud)
      : child_([&] {
          process::SpawnOptions options;
          options.path = binary;
          options.args = {"--link", link, "--baud", std::to_string(baud), "--log-level", "warn"};
          options.stdout_to = process::Output::kNull;
          return options;
        }()) {
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    while (!std::filesystem::exists(link)) {
      if (Clock::now() > deadline) throw std::runtime_error("the simulator made no " + link);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  ~Simulator() { child_.Stop(std::chrono::milliseconds(3000)); }
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

 private:
  process::Child child_;
};

Row Measure(const std::string& binary, int baud, int return_delay, bool fast, int warmup,
            int cycles) {
  char dir_template[] = "/tmp/tentacle-bench-bus-XXXXXX";
  const char* dir = mkdtemp(dir_template);
  if (dir == nullptr) throw std::runtime_error("mkdtemp failed");
  const std::string link = std::string(dir) + "/dxl";
  Row row;
  row.baud = baud;
  row.return_delay = return_delay;
  row.fast = fast;
  {
    Simulator simulator(binary, link, baud);
    dynamixel::Bus bus(serial::SerialPort(link, baud), std::chrono::milliseconds(20));
    dynamixel::Xm430Options options;
    options.fast_sync_read = fast;
    dynamixel::Xm430Pair pair(bus, options);
    pair.Configure();
    for (std::uint8_t id : options.ids) {
      bus.Write1(id, dynamixel::xm430::kReturnDelayTime.address,
                 static_cast<std::uint8_t>(return_delay));
    }
    pair.EnableTorque(true);
    std::array<dynamixel::ServoState, 2> states{};
    const std::array<double, 2> goal{0.3, -0.3};
    for (int i = 0; i < warmup; ++i) pair.Cycle(goal, states);
    std::vector<double> durations_us;
    durations_us.reserve(static_cast<std::size_t>(cycles));
    const auto start = Clock::now();
    for (int i = 0; i < cycles; ++i) {
      const auto t0 = Clock::now();
      try {
        pair.Cycle(goal, states);
      } catch (const dynamixel::BusError&) {
        ++row.errors;
      }
      durations_us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
    }
    const double total_s = std::chrono::duration<double>(Clock::now() - start).count();
    pair.SafeStop();
    std::sort(durations_us.begin(), durations_us.end());
    double sum = 0.0;
    for (double d : durations_us) sum += d;
    row.cycles = cycles;
    row.cycles_per_s = cycles / total_s;
    row.mean_us = sum / cycles;
    row.p50_us = durations_us[durations_us.size() / 2];
    row.p99_us = durations_us[std::min(durations_us.size() - 1, durations_us.size() * 99 / 100)];
    row.max_us = durations_us.back();
    const int bytes = fast ? kCycleBytesFast : kCycleBytesSync;
    row.wire_us = bytes * 10.0 * 1e6 / baud + (fast ? 1 : 2) * return_delay * 2.0;
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return row;
}

int Main(int argc, char** argv) {
  std::string simulator;
  std::string bauds = "1000000,4000000";
  std::string delays = "0,250";
  int cycles = 3000;
  int warmup = 200;
  bool fast = false;
  app::Cli cli("tentacle-bench-bus",
               "Bus cycles per second of Xm430Pair::Cycle against tentacle-sim-dynamixel.");
  app::Flags& flags = cli.flags();
  flags.AddString("sim", "tentacle-sim-dynamixel to start (default: beside this program)",
                  &simulator);
  flags.AddString("bauds", "comma-separated bus speeds, bit/s", &bauds);
  flags.AddString("return-delays", "comma-separated Return Delay Time values (2 us units)",
                  &delays);
  flags.AddInt("cycles", "timed cycles per configuration", &cycles);
  flags.AddInt("warmup", "untimed cycles first", &warmup);
  flags.AddBool("fast", "also measure with Fast Sync Read", &fast);
  if (auto code = cli.Parse(argc, argv)) return *code;
  if (cycles < 10 || warmup < 0) return cli.UsageError("--cycles must be >= 10, --warmup >= 0");
  if (simulator.empty()) {
    simulator = (std::filesystem::read_symlink("/proc/self/exe").parent_path().parent_path() /
                 "bin" / "tentacle-sim-dynamixel")
                    .string();
  }
  std::printf("%9s %6s %5s %8s %10s %9s %9s %9s %9s %9s %6s\n", "baud", "delay", "read", "cycles",
              "cycles/s", "mean_us", "p50_us", "p99_us", "max_us", "wire_us", "errors");
  try {
    for (int baud : ParseList(bauds)) {
      for (int delay : ParseList(delays)) {
        for (int mode = 0; mode < (fast ? 2 : 1); ++mode) {
          const Row r = Measure(simulator, baud, delay, mode == 1, warmup, cycles);
          std::printf("%9d %6d %5s %8d %10.0f %9.1f %9.1f %9.1f %9.1f %9.1f %6d\n", r.baud,
                      r.return_delay, r.fast ? "fast" : "sync", r.cycles, r.cycles_per_s, r.mean_us,
                      r.p50_us, r.p99_us, r.max_us, r.wire_us, r.errors);
          std::fflush(stdout);
        }
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "tentacle-bench-bus: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace tentacle::sim_dynamixel

int main(int argc, char** argv) { return tentacle::sim_dynamixel::Main(argc, argv); }
