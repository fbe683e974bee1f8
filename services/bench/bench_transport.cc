// tentacle-bench-transport: measures what the transport library costs on the data path. One
// binary, two processes on one host: the parent publishes a small sample (EmgFrame, with the QoS
// of tentacle/emg/raw) at a fixed rate and starts itself again as the subscriber, which takes
// each sample, computes receive time minus source time on the shared CLOCK_REALTIME and counts
// lost samples from a per-path sequence number. One run measures two paths, each on its own
// topic: the transport library (Node, Writer, Reader) and a hand-written program on the bare
// Fast DDS DDS-layer API with the same QoS and the same participant transports. By default the
// two paths take turns in 1 s slices with the endpoints of both set up throughout, so that the
// load of a shared machine falls on both alike; --schedule sequential measures the library,
// then the bare program, each continuously and with fresh participants. The subscriber reports
// on its stdout pipe; the parent prints one JSON line on stdout.
//
// Files: bench.h (configuration, constants, exit codes), paths.h with library_path.cc and
// bare_path.cc (the two measured paths), collector.h (what the subscriber measures),
// subscriber.cc, publisher.cc and round.cc (the two roles), pipe_lines.h (the JSON lines between
// the processes), child_process.h (the subscriber process).
#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "bench.h"
#include "tentacle/app/app.h"
#include "tentacle/transport/domain.h"

namespace tentacle::bench {
namespace {

int Main(int argc, char** argv) {
  app::App app(
      "tentacle-bench-transport",
      "Measures one-way latency and loss of a small sample (EmgFrame with the QoS of\n"
      "tentacle/emg/raw) between this process and a subscriber process it starts, through the\n"
      "transport library and through the bare Fast DDS API with identical QoS and transports,\n"
      "and prints one JSON line on stdout (logs go to stderr). The alternating schedule gives\n"
      "both paths the same machine load; sequential runs each path continuously, one after the\n"
      "other. --qos-profiles only affects the library path. --security DIR measures every path\n"
      "a second time on secured participants (identity bench-transport of that folder).\n"
      "Exit codes: 0 ok, 1 error or\n"
      "subscriber failure, 2 bad flags, 3 samples lost, 4 --check: library p50 above 1.10 x\n"
      "bare p50.");
  std::string role = "publisher";
  std::string mode = "both";
  std::string schedule = "alternating";
  double duration_s = 10.0;
  double rate_hz = 1000.0;
  bool check = false;
  app.flags().AddDouble("duration-s", "measured seconds per path", &duration_s);
  app.flags().AddDouble("rate-hz", "publication rate, Hz", &rate_hz);
  app.flags().AddString("mode", "both | library | bare: the paths to measure", &mode);
  app.flags().AddString("schedule",
                        "alternating (1 s turns, both paths set up throughout) | sequential "
                        "(library, then bare)",
                        &schedule);
  app.flags().AddBool("check", "also fail (exit 4) when library p50 > 1.10 x bare p50 (mode both)",
                      &check);
  app.flags().AddString("role", "publisher | subscriber (internal: the subscriber process)", &role);
  if (auto code = app.Parse(argc, argv)) return *code;
  // A vanished peer must show up as a failed write, not kill the process.
  (void)::signal(SIGPIPE, SIG_IGN);

  if (role != "publisher" && role != "subscriber") {
    spdlog::error("--role '{}' is neither publisher nor subscriber", role);
    return kBadFlags;
  }
  std::vector<std::string> paths;
  if (mode == "both") {
    paths = {kLibraryPath, kBarePath};
  } else if (mode == kLibraryPath || mode == kBarePath) {
    paths = {mode};
  } else {
    spdlog::error("--mode '{}' is not both, library or bare", mode);
    return kBadFlags;
  }
  if (schedule != "sequential" && schedule != "alternating") {
    spdlog::error("--schedule '{}' is not sequential or alternating", schedule);
    return kBadFlags;
  }
  // --security DIR (or TENTACLE_SECURITY): each path again on secured participants. The
  // unsecured paths must stay unsecured, so the environment's folder is taken here and removed.
  std::string security_dir = app.NodeOptions().security_dir;
  if (const char* env = std::getenv("TENTACLE_SECURITY"); security_dir.empty() && env != nullptr) {
    security_dir = env;
  }
  unsetenv("TENTACLE_SECURITY");
  unsetenv("TENTACLE_SECURITY_IDENTITY");
  if (!security_dir.empty() && role == "publisher") {
    const std::size_t plain = paths.size();
    for (std::size_t i = 0; i < plain; ++i) paths.push_back(paths[i] + kSecuredSuffix);
  }
  if (check && mode != "both") {
    spdlog::error("--check compares both paths: it needs --mode both");
    return kBadFlags;
  }
  if (!(rate_hz > 0 && rate_hz <= 20000)) {
    spdlog::error("--rate-hz {} is outside (0, 20000]", rate_hz);
    return kBadFlags;
  }
  if (!(duration_s > 0) || rate_hz * duration_s > kMaxSamplesPerPath || rate_hz * duration_s < 1) {
    spdlog::error("--duration-s {} at {} Hz must give 1 to {} samples", duration_s, rate_hz,
                  kMaxSamplesPerPath);
    return kBadFlags;
  }

  Config config;
  const transport::NodeOptions node_options = app.NodeOptions();
  config.name = node_options.name;
  config.profiles_file = node_options.profiles_file;
  config.rate_hz = rate_hz;
  config.duration_s = duration_s;
  config.security_dir =
      security_dir.empty() ? "" : std::filesystem::absolute(security_dir).string();
  // Resolved once here, as a Node resolves them, so both processes and both paths use the same
  // domain and transports.
  try {
    config.domain = transport::ResolveDomain(node_options.domain_id);
    config.transport = transport::ResolveTransport(node_options.transport);
  } catch (const transport::TransportError& error) {
    spdlog::error("{}", error.what());
    return kBadFlags;
  }
  const transport::TopicQos qos = BenchQos(kLibraryTopic);
  if (qos.deadline_ms > 0 && 1000.0 / rate_hz > qos.deadline_ms) {
    spdlog::warn("at {} Hz every sample misses the {} ms deadline of the raw-EMG QoS", rate_hz,
                 qos.deadline_ms);
  }

  try {
    if (role == "subscriber") return RunSubscriber(config, app);
    // stdout carries exactly one JSON line; anything else that prints there goes to stderr.
    const int json_fd = ::dup(STDOUT_FILENO);
    ::dup2(STDERR_FILENO, STDOUT_FILENO);
    spdlog::info("tentacle-bench-transport: {} ({}) on domain {} ({}), {} s per path at {} Hz",
                 mode, schedule, config.domain, transport::TransportName(config.transport),
                 duration_s, rate_hz);
    return RunPublisher(config, paths, schedule == "alternating", check, app, json_fd);
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return kError;
  }
}

}  // namespace
}  // namespace tentacle::bench

int main(int argc, char** argv) { return tentacle::bench::Main(argc, argv); }
