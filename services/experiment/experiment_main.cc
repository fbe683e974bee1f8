// tentacle-experiment: the paper's experiments on the simulated rig, as a report
// (docs/experiments.md). Each configuration is one run of the whole sim rig (tentacle-launch
// with deploy/sim-rig/manifest.txtpb) with a session this tool writes, recorded by the rig's
// own recorder; the intervals are read off the recording (libs/experiment).
//
// Exit codes: 0 report written; 1 a run failed or its recording could not be read; 2 bad
// command line.
#include <signal.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "tentacle/app/cli.h"
#include "tentacle/config/text_config.h"
#include "tentacle/experiment/report.h"
#include "tentacle/experiment/response.h"
#include "tentacle/experiment/svg.h"
#include "tentacle/experiment/zones.h"
#include "tentacle/process/child.h"
#include "tentacle/textio/lines.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kSummary =
    "Runs the paper's experiments on the simulated rig and writes report.md, report.json and\n"
    "figures/ to --output (default: build/report). EXPERIMENT: response (the response time,\n"
    "onset -> threshold -> goal on the bus -> first motion, in the paper's one-channel biceps\n"
    "configuration, the shipped one-channel mode and the two-channel mode), zones (the haptic\n"
    "test: randomised target zones, a hidden reference, border -> tactor onset latency).\n"
    "Exit codes: 0 report written, 1 a run failed, 2 bad command line.";

std::string SelfDir() {
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof(self) - 1);
  if (n <= 0) return ".";
  self[n] = '\0';
  return fs::path(self).parent_path().string();
}

// The file's text, "" when it cannot be read (the callers check what they parse).
std::string Slurp(const std::string& path) {
  std::string text, error;
  return tentacle::textio::ReadWholeFile(path, &text, &error) ? text : std::string();
}

void WriteFile(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

double LoadAverage() {
  double one = -1;
  std::ifstream("/proc/loadavg") >> one;
  return one;
}

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return text;
}

json Machine() {
  utsname u{};
  uname(&u);
  return {{"host", u.nodename},
          {"kernel", std::string(u.sysname) + " " + u.release},
          {"cpus", static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN))}};
}

struct Options {
  std::string output, manifest, bin_dir;
  std::vector<std::string> configurations;  ///< response: these only (empty: all)
  int trials = 30, domain = 79, busy = 0;
  std::uint64_t seed = 1;
};

// `count` busy processes (the lab computer that is never idle), ended with the returned objects.
std::vector<std::unique_ptr<tentacle::process::Child>> Busy(int count) {
  std::vector<std::unique_ptr<tentacle::process::Child>> hogs;
  for (int i = 0; i < count; ++i) {
    tentacle::process::SpawnOptions o;
    o.path = "/bin/sh";
    o.args = {"-c", "while :; do :; done"};
    o.parent_death_signal = SIGKILL;
    hogs.push_back(std::make_unique<tentacle::process::Child>(o));
  }
  return hogs;
}

// One run of the sim rig with `scenario` and `control_config`; returns the session's summary.
json RunRig(const Options& o, const fs::path& dir, const std::string& scenario_text,
            const std::string& control_text, std::int64_t* zero_ns) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scenario = dir / "scenario.txtpb", control = dir / "control.txtpb";
  WriteFile(scenario, scenario_text);
  WriteFile(control, control_text);
  // Time zero 4 s ahead: every service is up by then.
  *zero_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                 std::chrono::system_clock::now().time_since_epoch())
                 .count() +
             4'000'000'000LL;
  tentacle::process::SpawnOptions spawn;
  spawn.path = o.bin_dir + "/tentacle-launch";
  spawn.args = {o.manifest,
                "--domain",
                std::to_string(o.domain),
                "--run-dir",
                (dir / "rig").string(),
                "--summary-json",
                (dir / "summary.json").string(),
                "--start-at-ns",
                std::to_string(*zero_ns)};
  spawn.env = {"SCENARIO=" + scenario.string(), "CONTROL_CONFIG=" + control.string(),
               "RECORDINGS_DIR=" + dir.string(), "WEB_PORT=0"};
  spawn.stdout_to = tentacle::process::Output::kPipe;
  spawn.stderr_to = tentacle::process::Output::kStdout;
  spawn.parent_death_signal = SIGTERM;
  tentacle::process::Child launch(spawn);
  std::ofstream log(dir / "rig.log");
  while (launch.ReadStdout([&](std::string_view line) { log << line << '\n'; }) !=
         tentacle::process::Child::ReadResult::kEnd) {
  }
  const auto status = launch.Wait(std::chrono::seconds(30));
  if (!status || !status->success()) {
    throw std::runtime_error("the rig's run in " + dir.string() + " failed (" +
                             (status ? status->Text() : std::string("did not end")) +
                             "); its log: " + (dir / "rig.log").string());
  }
  const std::string text = Slurp((dir / "summary.json").string());
  json summary = json::parse(text, nullptr, false);
  if (summary.is_discarded()) {
    throw std::runtime_error("no session summary in " + (dir / "summary.json").string());
  }
  return summary;
}

// What a rig run's summary says of its conditions, in one line and as figures.
json RigConditions(const json& summary) {
  json rig = {{"deadline_misses_steady_state", summary.value("deadline_misses_steady_state", -1)},
              {"samples_lost", summary.value("samples_lost", -1)},
              {"calibration", summary.value("calibration", std::string("?"))},
              {"recording", summary.value("recording", std::string())}};
  if (summary.contains("emg_to_bus_latency_ms")) {
    rig["emg_to_bus_p99_ms"] = summary["emg_to_bus_latency_ms"].value("p99", 0.0);
  }
  char line[256];
  std::snprintf(line, sizeof line,
                "calibration %s, %d steady-state deadline misses, %d samples lost, EMG->bus "
                "p99 %.2f ms",
                rig["calibration"].get<std::string>().c_str(),
                rig["deadline_misses_steady_state"].get<int>(), rig["samples_lost"].get<int>(),
                rig.value("emg_to_bus_p99_ms", 0.0));
  rig["summary"] = line;
  return rig;
}

// The conditions of a set of runs, in one line and as figures.
json Conditions(const Options& o, double load_before, double load_after, const char* what) {
  char line[320];
  std::snprintf(line, sizeof line,
                "%s, %d CPUs (%s), %d busy process(es) beside the rig, load average %.2f before "
                "and %.2f after; %d trials %s, seed %llu",
                UtcNow().c_str(), Machine()["cpus"].get<int>(),
                Machine()["kernel"].get<std::string>().c_str(), o.busy, load_before, load_after,
                o.trials, what, static_cast<unsigned long long>(o.seed));
  return {{"date", UtcNow()},
          {"machine", Machine()},
          {"busy_processes", o.busy},
          {"load_average_before", load_before},
          {"load_average_after", load_after},
          {"trials", o.trials},
          {"seed", o.seed},
          {"summary", line}};
}

json RunZones(const Options& o, const fs::path& out) {
  using namespace tentacle::experiment;
  spdlog::info("zones: {} trials, seed {}", o.trials, o.seed);
  const double load_before = LoadAverage();
  const ZonePlan plan = PlanZoneTrials(o.trials, o.seed);
  const ResponseConfiguration& two = ResponseConfigurations().back();
  std::int64_t zero_ns = 0;
  const fs::path dir = out / "runs" / "zones";
  const json summary =
      RunRig(o, dir, tentacle::config::ToText(plan.scenario), two.control_config, &zero_ns);
  const json rig = RigConditions(summary);
  const auto rotation = ReadRotation(rig["recording"]);
  const auto tactors = ReadTactorLog((dir / "rig" / "tactors.csv").string());
  const auto trials = AnalyzeZones(plan.trials, zero_ns, rotation, tactors);
  json report = ZonesReport(trials);
  report["rig"] = rig;
  report["conditions"] = Conditions(o, load_before, LoadAverage(), "in one rig run");
  report["paper"] = {{"participants", 8}, {"trials", "more than 30"}, {"identified", "all"}};
  // The hidden reference, as the paper's LED log: every border crossed, when.
  std::ofstream reference(dir / "reference.csv");
  reference << "t_ns,zone_entered\n";
  for (const BorderCrossing& c : ReferenceCrossings(rotation)) {
    reference << c.t_ns << ',' << c.zone << '\n';
  }
  std::vector<BarRow> rows;
  for (const ZoneTrial& t : trials) {
    rows.push_back({"trial " + std::to_string(t.plan.index + 1) + ": target " +
                        std::to_string(t.plan.target_zone) + ", answer " + std::to_string(t.answer),
                    {t.stop_rotation_deg}});
  }
  WriteFile(
      out / "figures" / "zones.svg",
      StackedBars(
          "Where each trial stopped (motor rotation) and the zones, seed " + std::to_string(o.seed),
          {"rotation at the stop"}, rows, "degrees of motor rotation",
          {{10, 200, 10, "zone 1"}, {200, 400, 200, "zone 2"}, {400, 600, 400, "zone 3"}}));
  return report;
}

json RunResponse(const Options& o, const fs::path& out) {
  using namespace tentacle::experiment;
  json configurations = json::array();
  const double load_before = LoadAverage();
  for (const ResponseConfiguration& c : ResponseConfigurations()) {
    if (!o.configurations.empty() && std::find(o.configurations.begin(), o.configurations.end(),
                                               c.name) == o.configurations.end()) {
      continue;
    }
    spdlog::info("response: {} ({} trials, seed {})", c.name, o.trials, o.seed);
    const ResponsePlan plan = PlanResponseTrials(c, o.trials, o.seed);
    std::int64_t zero_ns = 0;
    const fs::path dir = out / "runs" / ("response_" + c.name);
    const json summary =
        RunRig(o, dir, tentacle::config::ToText(plan.scenario), c.control_config, &zero_ns);
    const json rig = RigConditions(summary);
    std::vector<ActivationSample> activations;
    std::vector<MotorSample> motor;
    ReadResponseSamples(rig["recording"], &activations, &motor);
    const auto trials = AnalyzeResponse(plan.trials, zero_ns, activations, motor);
    json report = ResponseReport(c, trials);
    report["rig"] = rig;
    report["seed"] = o.seed;
    configurations.push_back(report);

    std::vector<BarRow> rows;
    for (const ResponseTrial& t : trials) {
      BarRow row;
      row.label =
          "trial " + std::to_string(t.plan.index + 1) + (t.plan.channel == 1 ? " (triceps)" : "");
      if (t.complete)
        row.segments = {t.onset_to_threshold_ms, t.threshold_to_bus_ms, t.bus_to_motion_ms};
      else
        row.label += ": no " + t.missing;
      rows.push_back(row);
    }
    WriteFile(
        out / "figures" / ("response_" + c.name + ".svg"),
        StackedBars(
            "Response time per trial, " + c.name + " (seed " + std::to_string(o.seed) + ")",
            {"onset -> threshold", "threshold -> goal on the bus", "goal -> first motion"}, rows,
            "ms from the EMG onset",
            {{kPaperResponseMeanMs - kPaperResponseSdMs, kPaperResponseMeanMs + kPaperResponseSdMs,
              kPaperResponseMeanMs, "paper: 77 ± 19 ms"}}));
  }
  json conditions = Conditions(o, load_before, LoadAverage(),
                               "per configuration, one rig run each, one after the other");
  return {{"configurations", configurations},
          {"conditions", conditions},
          {"paper",
           {{"mean_ms", tentacle::experiment::kPaperResponseMeanMs},
            {"sd_ms", tentacle::experiment::kPaperResponseSdMs},
            {"trials", tentacle::experiment::kPaperResponseTrials},
            {"optimal_range_ms",
             {tentacle::experiment::kOptimalLowMs, tentacle::experiment::kOptimalHighMs}}}}};
}

}  // namespace

int main(int argc, char** argv) {
  tentacle::app::Cli cli("tentacle-experiment", kSummary);
  std::vector<std::string> experiments;
  Options o;
  o.bin_dir = SelfDir();
  o.output = (fs::path(o.bin_dir) / ".." / "report").lexically_normal().string();
  o.manifest = std::string(TENTACLE_SOURCE_DIR) + "/deploy/sim-rig/manifest.txtpb";
  int seed = 1;
  cli.flags().AllowPositional("EXPERIMENT", "response | zones", &experiments);
  cli.flags().AddString("output", "folder of the report (default: build/report)", &o.output);
  cli.flags().AddInt("trials", "trials per configuration (the paper: 30)", &o.trials);
  cli.flags().AddInt("seed", "seed of the trials' contractions", &seed);
  cli.flags().AddInt("domain", "DDS domain of the rig's runs", &o.domain);
  cli.flags().AddInt("busy", "busy processes beside the rig (a loaded lab computer)", &o.busy);
  cli.flags().AddString("manifest", "the sim rig's launch manifest", &o.manifest);
  std::string configurations;
  cli.flags().AddString("configurations",
                        "response: comma-separated configurations to run (default: all of "
                        "one_channel_biceps, one_channel_flick, two_channel)",
                        &configurations);
  if (auto code = cli.Parse(argc, argv)) return *code;
  if (experiments.size() != 1) return cli.UsageError("give one EXPERIMENT: response or zones");
  const std::string experiment = experiments[0];
  if (experiment != "response" && experiment != "zones") {
    return cli.UsageError("unknown EXPERIMENT '" + experiment + "' (expected: response, zones)");
  }
  if (o.trials < 1 || o.trials > 500) return cli.UsageError("--trials must be in 1..500");
  if (seed < 0) return cli.UsageError("--seed must be >= 0");
  if (o.domain < 0 || o.domain > 101) return cli.UsageError("--domain must be in 0..101");
  if (o.busy < 0 || o.busy > 16) return cli.UsageError("--busy must be in 0..16");
  o.seed = static_cast<std::uint64_t>(seed);
  std::stringstream names(configurations);
  for (std::string name; std::getline(names, name, ',');) {
    if (name.empty()) continue;
    const auto& known = tentacle::experiment::ResponseConfigurations();
    if (std::none_of(known.begin(), known.end(), [&](const auto& c) { return c.name == name; })) {
      return cli.UsageError("--configurations: unknown configuration '" + name +
                            "' (one_channel_biceps, one_channel_flick, two_channel)");
    }
    o.configurations.push_back(name);
  }

  const fs::path out(o.output);
  try {
    auto hogs = Busy(o.busy);
    // The sections of an earlier run stay: `response` then `zones` build one report.
    json report = json::parse(Slurp((out / "report.json").string()), nullptr, false);
    if (!report.is_object()) report = json::object();
    report["generated_by"] = "tentacle-experiment";
    report["date"] = UtcNow();
    if (experiment == "response") report["response"] = RunResponse(o, out);
    if (experiment == "zones") report["zones"] = RunZones(o, out);
    hogs.clear();
    WriteFile(out / "report.json", report.dump(2) + "\n");
    std::string md = "# Tentacle: the paper's experiments on the simulated rig\n\n";
    md += "Written by `tentacle-experiment` on " + report["date"].get<std::string>() +
          "; every figure is in report.json.\n\n";
    if (report.contains("response"))
      md += tentacle::experiment::ResponseMarkdown(report["response"]);
    if (report.contains("zones")) md += tentacle::experiment::ZonesMarkdown(report["zones"]);
    WriteFile(out / "report.md", md);
    std::printf("report: %s\n", (out / "report.md").string().c_str());
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return tentacle::app::kExitFailure;
  }
  return 0;
}
