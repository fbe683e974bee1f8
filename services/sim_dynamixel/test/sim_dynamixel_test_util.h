// Shared by the two halves of sim_dynamixel_test (the driver against the simulator; the plant's
// contact, stall and wire timing): tentacle-sim-dynamixel started on its own pty link in the
// test's temporary directory, the real bus opened on it, and an actuation-like loop that records
// the states read back.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "process.h"
#include "tentacle/dynamixel/bus.h"
#include "tentacle/dynamixel/control_table.h"
#include "tentacle/dynamixel/xm430_driver.h"
#include "tentacle/serial/serial_port.h"

namespace tentacle::testing::sim_dynamixel_test {

namespace xm = dynamixel::xm430;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

inline std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

inline bool IsEvent(const std::string& line, const std::string& event) {
  return line.find("\"event\":\"" + event + "\"") != std::string::npos;
}

/// The simulator on its own link in the test's temporary directory.
class Simulator {
 public:
  explicit Simulator(const std::string& name, std::vector<std::string> extra = {},
                     int baud = 1'000'000)
      : baud_(baud) {
    dir_ = ::testing::TempDir() + "/simdxl-" + name + "-" + std::to_string(::getpid());
    link_ = dir_ + "/dxl";
    stderr_path_ = dir_ + ".stderr.txt";
    // The test drives it from an ordinary thread, so the simulator runs under the default
    // scheduler too (on a rig both run in real time, docs/realtime.md).
    std::vector<std::string> args = {"--link",        link_, "--baud", std::to_string(baud),
                                     "--rt-priority", "0"};
    args.insert(args.end(), extra.begin(), extra.end());
    process_ = std::make_unique<ChildProcess>(BinPath("tentacle-sim-dynamixel"), args,
                                              std::vector<std::string>{}, stderr_path_);
    ready_ = process_
                 ->WaitForLine([](const std::string& l) { return IsEvent(l, "ready"); },
                               milliseconds(10000))
                 .has_value();
  }

  ~Simulator() {
    process_.reset();  // ends the simulator (SIGTERM, then SIGKILL)
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);  // a killed simulator leaves its link behind
    std::filesystem::remove(stderr_path_, ec);
  }
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  bool ready() const { return ready_; }
  const std::string& link() const { return link_; }
  ChildProcess& process() { return *process_; }
  std::string Stderr() const {
    std::ifstream in(stderr_path_);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  std::unique_ptr<dynamixel::Bus> OpenBus() const {
    return std::make_unique<dynamixel::Bus>(serial::SerialPort(link_, baud_), milliseconds(250));
  }

 private:
  int baud_;
  std::string dir_;
  std::string link_;
  std::string stderr_path_;
  std::unique_ptr<ChildProcess> process_;
  bool ready_ = false;
};

struct Reading {
  std::int64_t t_ns;
  std::array<dynamixel::ServoState, 2> states;
};

/// Cycles every ~2 ms for `duration`, as the actuation loop would.
inline std::vector<Reading> RunFor(dynamixel::Xm430Pair& pair, const std::array<double, 2>& goal,
                                   milliseconds duration) {
  std::vector<Reading> readings;
  const auto end = Clock::now() + duration;
  auto next = Clock::now();
  while (Clock::now() < end) {
    Reading reading{};
    pair.Cycle(goal, reading.states);
    reading.t_ns = NowNs();
    readings.push_back(reading);
    next += milliseconds(2);
    std::this_thread::sleep_until(next);
  }
  return readings;
}

inline double Mean(const std::vector<double>& v) {
  double sum = 0.0;
  for (double x : v) sum += x;
  return v.empty() ? std::nan("") : sum / static_cast<double>(v.size());
}

}  // namespace tentacle::testing::sim_dynamixel_test
