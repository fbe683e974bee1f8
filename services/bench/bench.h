// tentacle-bench-transport's shared vocabulary: the run's configuration, its topics, paths and
// timeouts, its exit codes, and the two roles a process takes (bench_transport.cc has the
// overview).
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tentacle/app/app.h"
#include "tentacle/transport/domain.h"
#include "tentacle/transport/qos_table.h"

namespace tentacle::bench {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

// Topics of their own, so a rig running on the same domain never sees benchmark samples.
inline const std::string kLibraryTopic = "tentacle/bench/library";
inline const std::string kBareTopic = "tentacle/bench/bare";
inline const std::string kLibraryPath = "library";
inline const std::string kBarePath = "bare";
// With --security DIR every path is measured a second time on secured participants (DDS
// Security: authenticated, access-controlled, encrypted), on a topic of its own:
// "library+security".
inline const std::string kSecuredSuffix = "+security";
// The identity the secured paths use in that folder (a shipped grant: tentacle/bench/*).
inline const std::string kBenchIdentity = "bench-transport";

constexpr std::chrono::milliseconds kWarmUp{200};
// Alternating schedule: each path publishes for kSlice, then rests while the other one does.
constexpr std::chrono::seconds kSlice{1};
constexpr std::chrono::milliseconds kSliceWarmUp{20};
constexpr std::chrono::seconds kMatchTimeout{15};
// After the last sample the subscriber waits this long for stragglers (reliable repairs come
// with the 100 ms heartbeat) before it calls the rest lost.
constexpr std::chrono::seconds kDrainTimeout{3};
// Slack for the subscriber's reply beyond the drain, and for process start and teardown.
constexpr std::chrono::seconds kReplyTimeout{10};
constexpr std::chrono::seconds kReapTimeout{5};
constexpr std::chrono::seconds kKillTimeout{2};
constexpr double kCheckRatio = 1.10;
constexpr double kMaxSamplesPerPath = 10'000'000;  // keeps the subscriber's buffer bounded

enum ExitCode : int { kOk = 0, kError = 1, kBadFlags = 2, kLost = 3, kCheckFailed = 4 };

class BenchError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Config {
  std::string name;
  int domain = 0;
  transport::TransportKind transport = transport::TransportKind::kLocal;
  std::string profiles_file;
  double rate_hz = 1000.0;
  double duration_s = 10.0;
  std::string security_dir;  ///< the secured paths' folder ("": none measured)
  bool secured = false;      ///< this path's participants are secured

  std::uint32_t samples() const {
    return static_cast<std::uint32_t>(std::llround(rate_hz * duration_s));
  }
  std::chrono::nanoseconds period() const {
    return std::chrono::nanoseconds(std::llround(1e9 / rate_hz));
  }
};

// Rounds to 1/`per_unit` (dividing by the exact integer keeps JSON free of 2827.7000000000003).
inline double Round(double value, double per_unit) {
  return std::round(value * per_unit) / per_unit;
}

/// The raw-EMG entry of the QoS table (the topic the library's 1 kHz streams are built for),
/// on `topic`: the QoS of both paths.
transport::TopicQos BenchQos(const std::string& topic);

/// The subscriber process (--role subscriber): serves the parent's commands on stdin.
int RunSubscriber(const Config& config, const app::App& app);

/// The publisher process: starts the subscriber, measures `paths` (alternating or one after the
/// other), and writes the one JSON report line to `json_fd`. Returns an ExitCode.
int RunPublisher(const Config& config, const std::vector<std::string>& paths, bool alternating,
                 bool check, const app::App& app, int json_fd);

}  // namespace tentacle::bench
