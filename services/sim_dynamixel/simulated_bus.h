// Two simulated XM430-W210-R (IDs 1 and 2) on a pty with libs/plant behind them, paced as the
// wire at the bus speed would carry their bytes (docs/simulator-dynamixel.md). Run() is the
// process's one loop: it polls the pty and a signalfd, so no signal handler ever runs in it.
#pragma once

#include <cstdint>
#include <memory>

#include "tentacle/plant/plant.h"
#include "tentacle/serial/pty.h"

namespace tentacle::sim_dynamixel {

/// CLOCK_MONOTONIC (the steady clock every process on the machine shares), ns: the t_ns of the
/// simulator's JSON lines.
std::int64_t NowNs();

class SimulatedBus {
 public:
  /// `baud` is the bus speed until the servos' Baud Rate changes it; `firmware` the version they
  /// report.
  SimulatedBus(serial::Pty& pty, const plant::PlantParams& params, int baud, std::uint8_t firmware);
  ~SimulatedBus();
  SimulatedBus(const SimulatedBus&) = delete;
  SimulatedBus& operator=(const SimulatedBus&) = delete;

  /// Serves the host until `signal_fd` (a signalfd of SIGINT/SIGTERM) is readable or ppoll fails.
  void Run(int signal_fd);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tentacle::sim_dynamixel
