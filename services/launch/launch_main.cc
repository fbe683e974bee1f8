// tentacle-launch MANIFEST [--host NAME] [--domain N]: starts the services of one host from a
// manifest, restarts crashed ones per policy, prefixes their logs, and stops them all on Ctrl-C
// (or when the manifest's session service ends, e.g. a scripted grasp).
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>

#include <spdlog/spdlog.h>

#include "tentacle/app/app.h"
#include "tentacle/app/realtime.h"
#include "tentacle/config/launch.pb.h"
#include "tentacle/config/text_config.h"
#include "tentacle/launch/kernel_workers.h"
#include "tentacle/launch/supervisor.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  tentacle::app::App app("tentacle-launch",
                         "Starts, supervises and stops the services of one host of a rig.");
  std::vector<std::string> positional;
  std::string host;
  std::string run_dir;
  std::string summary_json;
  bool list = false;
  std::string start_at_ns;
  app.flags().AllowPositional("MANIFEST", "launch manifest (Protobuf text, deploy/<rig>/)",
                              &positional);
  app.flags().AddString("host", "start only the services of this host (default: all)", &host);
  app.flags().AddString(
      "run-dir", "folder for links, logs and results (default: a new one in /tmp)", &run_dir);
  app.flags().AddString(
      "summary-json", "where the session writes its JSON summary (${SUMMARY_JSON})", &summary_json);
  app.flags().AddBool("list", "print the services that would start, then exit", &list);
  app.flags().AddString("start-at-ns",
                        "${START_NS}, the session's time zero, as CLOCK_REALTIME ns (default: now "
                        "+ the manifest's start_delay_s); give every host of a rig the same one",
                        &start_at_ns);
  int kernel_workers_only = 0;
  app.flags().AddInt("kernel-workers-only",
                     "start no manifest: keep the kernel's unbound workers (the tty receive path) "
                     "at this SCHED_FIFO priority until stopped, then put them back (the "
                     "tentacle-kworkers systemd unit; docs/realtime.md)",
                     &kernel_workers_only);
  if (auto code = app.Parse(argc, argv)) return *code;
  if (kernel_workers_only != 0) {
    if (kernel_workers_only < 1 || kernel_workers_only > 99 || !positional.empty()) {
      std::fprintf(stderr,
                   "tentacle-launch: --kernel-workers-only takes a priority 1..99 and "
                   "no MANIFEST\n");
      return 2;
    }
    tentacle::launch::KernelWorkerBoost workers(kernel_workers_only);
    if (!workers.problem().empty()) {
      spdlog::error("kernel workers: {}", workers.problem());
      return 1;
    }
    spdlog::info("kernel workers at SCHED_FIFO {} ({} so far) until stopped", kernel_workers_only,
                 workers.raised());
    while (!app.WaitFor(std::chrono::seconds(1))) {
    }
    return 0;
  }
  if (positional.size() != 1) {
    std::fprintf(stderr, "tentacle-launch: give exactly one MANIFEST (see --help)\n");
    return 2;
  }
  try {
    const std::string manifest_path = positional[0];
    tentacle::config::LaunchManifest manifest;
    tentacle::config::LoadTextFile(manifest_path, manifest);

    if (run_dir.empty()) {
      char pattern[] = "/tmp/tentacle-run-XXXXXX";
      if (mkdtemp(pattern) == nullptr) throw std::runtime_error("cannot create a run folder");
      run_dir = pattern;
    }
    fs::create_directories(run_dir);
    const auto options = app.NodeOptions();
    // --security DIR: every service secured with that folder (it reaches them as
    // TENTACLE_SECURITY, before any manifest's `security`).
    if (!options.security_dir.empty()) {
      setenv("TENTACLE_SECURITY", fs::absolute(options.security_dir).string().c_str(), 1);
    }
    const char* env_domain = std::getenv("TENTACLE_DOMAIN");
    const std::string domain = options.domain_id >= 0  ? std::to_string(options.domain_id)
                               : env_domain != nullptr ? env_domain
                                                       : "0";
    char self[4096] = {0};
    const ssize_t n = readlink("/proc/self/exe", self, sizeof(self) - 1);
    const std::string bin_dir =
        n > 0 ? fs::path(std::string(self, static_cast<std::size_t>(n))).parent_path().string()
              : ".";
    const auto now_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                            std::chrono::system_clock::now().time_since_epoch())
                            .count();
    std::int64_t start_ns = now_ns + static_cast<std::int64_t>(manifest.start_delay_s() * 1e9);
    if (!start_at_ns.empty()) {
      std::size_t used = 0;
      long long parsed = -1;
      try {
        parsed = std::stoll(start_at_ns, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      const bool digits_only =
          !start_at_ns.empty() && std::isdigit(static_cast<unsigned char>(start_at_ns[0])) != 0;
      if (used != start_at_ns.size() || parsed <= 0 || !digits_only) {
        spdlog::error("--start-at-ns: '{}' is not a positive integer of nanoseconds", start_at_ns);
        return 2;
      }
      // A time zero more than a day away is a unit mistake (seconds, milliseconds), not a plan.
      constexpr std::int64_t kDayNs = 86'400'000'000'000;
      if (parsed < now_ns - kDayNs || parsed > now_ns + kDayNs) {
        spdlog::error(
            "--start-at-ns: {} is more than a day from now ({} ns since the epoch); "
            "give CLOCK_REALTIME in nanoseconds",
            start_at_ns, now_ns);
        return 2;
      }
      start_ns = parsed;
    }
    tentacle::launch::Variables variables{
        {"START_NS", std::to_string(start_ns)},
        {"DOMAIN", domain},
        {"RUN_DIR", fs::absolute(run_dir).string()},
        {"MANIFEST_DIR", fs::absolute(manifest_path).parent_path().string()},
        {"BIN_DIR", bin_dir},
        {"SUMMARY_JSON", summary_json.empty() ? (fs::absolute(run_dir) / "summary.json").string()
                                              : fs::absolute(summary_json).string()},
    };
    // ${UTC_TIME}: when this launch began, for file names (20261218T000054Z); ${SCENARIO_NAME}:
    // $SCENARIO's file name without folder and extension, when SCENARIO is set (the recording's
    // name in deploy/sim-rig/manifest.txtpb).
    const std::time_t now_s = static_cast<std::time_t>(now_ns / 1'000'000'000);
    std::tm utc{};
    gmtime_r(&now_s, &utc);
    char utc_time[32];
    std::strftime(utc_time, sizeof(utc_time), "%Y%m%dT%H%M%SZ", &utc);
    variables.emplace("UTC_TIME", utc_time);
    if (const char* scenario = std::getenv("SCENARIO"); scenario != nullptr && *scenario != '\0') {
      variables.emplace("SCENARIO_NAME", fs::path(scenario).stem().string());
    }
    // Any environment variable can be used too (e.g. DEMO_SECONDS=20 tentacle-launch ...);
    // the launcher's own names win.
    for (char** env = environ; env != nullptr && *env != nullptr; ++env) {
      const std::string entry = *env;
      const auto eq = entry.find('=');
      if (eq != std::string::npos) variables.emplace(entry.substr(0, eq), entry.substr(eq + 1));
    }
    auto services = tentacle::launch::ResolveServices(manifest, host, bin_dir, variables);
    for (auto& service : services) {
      service.env.push_back("TENTACLE_DOMAIN=" + domain);
      if (!options.transport.empty())
        service.env.push_back("TENTACLE_TRANSPORT=" + options.transport);
      if (!options.profiles_file.empty()) {
        service.env.push_back("FASTRTPS_DEFAULT_PROFILES_FILE=" + options.profiles_file);
      }
    }
    if (list) {
      for (const auto& s : services) {
        std::printf("%s: %s", s.name.c_str(), s.path.c_str());
        for (const auto& a : s.args) std::printf(" %s", a.c_str());
        std::printf("\n");
      }
      return 0;
    }
    if (services.empty()) {
      spdlog::error("no service of host '{}' in {}", host, manifest_path);
      return 2;
    }
    spdlog::info("{}: {} service(s){} on domain {}, run folder {}", manifest.name(),
                 services.size(), host.empty() ? "" : " of host " + host, domain, run_dir);
    std::optional<tentacle::launch::KernelWorkerBoost> workers;
    if (manifest.realtime() && manifest.kernel_worker_priority() > 0 &&
        !tentacle::app::RealtimeDisabledByEnvironment()) {
      workers.emplace(static_cast<int>(std::min(manifest.kernel_worker_priority(), 99u)));
      if (!workers->problem().empty()) {
        spdlog::warn("kernel workers stay under the default scheduler: {} (docs/realtime.md)",
                     workers->problem());
      } else {
        spdlog::info("kernel workers (tty receive path) at SCHED_FIFO {}: {} thread(s)",
                     manifest.kernel_worker_priority(), workers->raised());
      }
    }
    std::mutex out_mutex;
    tentacle::launch::Supervisor supervisor(std::move(services), [&](const std::string& line) {
      std::lock_guard<std::mutex> lock(out_mutex);
      std::fwrite(line.data(), 1, line.size(), stdout);
      std::fputc('\n', stdout);
      std::fflush(stdout);
    });
    const auto outcome = supervisor.Run([&] { return app.StopRequested(); });
    spdlog::info("{} (exit {})", outcome.reason, outcome.exit_code);
    return outcome.exit_code;
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return 1;
  }
}
