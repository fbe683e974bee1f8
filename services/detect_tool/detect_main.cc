// tentacle-detect: the contact detector run offline over a motor log, for labs checking it on
// their own recordings. Reads CSV with a header naming t_s (s) and current_ma (mA), optionally
// velocity (rad/s; without it the whole log is one motion), in any column order; each row is
// placed in time by its t_s, as the service places a sample by its bus time. Writes one row per
// detection (t_s,slope,threshold; slopes in mA/s) as CSV, or a JSON array with --json. The
// detector starts from the rig's defaults (or --paper-rule), then --config FILE (the service's
// detection_service.proto file), then the flags. Bad input is an error on stderr naming the file
// and line, and a non-zero exit.
#include <array>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "tentacle/app/cli.h"
#include "tentacle/config/text_config.h"
#include "tentacle/detection/contact_detector.h"
#include "tentacle/detection/contact_detector_settings.h"
#include "tentacle/detection/motor_log.h"

namespace {

constexpr const char* kProgram = "tentacle-detect";
constexpr int kExitBadInput = 1;
constexpr int kExitBadFlags = 2;

// The flag that sets the config field an error message starts with.
std::string FlagOf(const std::string& error) {
  static constexpr std::array<std::pair<const char*, const char*>, 10> kFields = {{
      {"sample_rate_hz", "--rate"},
      {"cutoff_hz", "--cutoff-hz"},
      {"median_samples", "--median"},
      {"settle_s", "--settle-s"},
      {"baseline_s", "--baseline-s"},
      {"k", "--k"},
      {"consecutive", "--consecutive"},
      {"motion_threshold_rad_s", "--motion-threshold"},
      {"min_sigma_ma_s", "--min-sigma"},
      {"max_gap_s", "--max-gap-s"},
  }};
  std::string field = error.substr(0, error.find(':'));
  for (const auto& [name, flag] : kFields) {
    if (field == name) return flag;
  }
  return field;
}

std::string FormatCsv(const std::vector<tentacle::detection::Detection>& detections) {
  std::ostringstream out;
  out << std::fixed;
  out << "t_s,slope,threshold\n";
  for (const auto& d : detections) {
    out << std::setprecision(6) << d.t_s << ',' << std::setprecision(3) << d.slope_ma_s << ','
        << d.threshold_ma_s << '\n';
  }
  return out.str();
}

std::string FormatJson(const std::vector<tentacle::detection::Detection>& detections) {
  nlohmann::json array = nlohmann::json::array();
  for (const auto& d : detections) {
    array.push_back({{"t_s", d.t_s},
                     {"slope", d.slope_ma_s},
                     {"threshold", d.threshold_ma_s},
                     {"mean", d.mean_ma_s},
                     {"std", d.std_ma_s},
                     {"filtered_ma", d.filtered_ma},
                     {"motion_start_s", d.motion_start_s},
                     {"velocity_gain", d.velocity_gain},
                     {"acceleration_gain", d.acceleration_gain}});
  }
  return array.dump(2) + "\n";
}

// Everything the command line sets; `config` starts from the base (defaults, --paper-rule,
// --config) the flags then override.
struct Options {
  tentacle::detection::ContactDetectorConfig config;
  std::string input;
  std::string output = "-";
  std::string config_path;
  bool paper_rule = false;
  bool json = false;
  bool help = false;
  bool version = false;
  bool ignore_direction = false;
  bool compensate = false;
  bool no_compensate = false;
  double rate_hz = 0.0;
  std::string log_level = "warn";
};

void AddFlags(tentacle::app::Flags& flags, Options& o) {
  o.rate_hz = o.config.sample_rate_hz;
  flags.AddString(
      "input", "motor log, CSV with t_s, current_ma[, velocity[, present_velocity]] ('-': stdin)",
      &o.input);
  flags.AddString("output", "where the detections go ('-': stdout)", &o.output);
  flags.AddBool("json", "write a JSON array of objects instead of CSV", &o.json);
  flags.AddString("config",
                  "detection_service.proto text file, as tentacle-detection reads it: its "
                  "detector block replaces the defaults; the flags below override it",
                  &o.config_path);
  flags.AddBool("paper-rule",
                "start from the paper's plain rule (no motion compensation, 15 Hz low-pass, "
                "0.2 s settling, 0.5 s baseline) instead of the rig's defaults",
                &o.paper_rule);
  flags.AddDouble("k", "threshold = mu + k sigma of the baseline slope", &o.config.k);
  flags.AddInt("consecutive", "contact after more than this many grid points above the threshold",
               &o.config.consecutive);
  flags.AddDouble("baseline-s", "baseline window, s", &o.config.baseline_s);
  flags.AddDouble("settle-s", "time after motion start before the baseline, s", &o.config.settle_s);
  flags.AddBool("robust", "median and 1.4826 MAD for the baseline instead of mean and std",
                &o.config.robust);
  flags.AddBool("compensate-motion",
                "fit friction and inertia from the present velocity (or the velocity) over the "
                "baseline and compare the residual slope (the default; needs a velocity column)",
                &o.compensate);
  flags.AddBool("no-compensate-motion", "compare the slope itself, as the paper's rule does",
                &o.no_compensate);
  flags.AddDouble("cutoff-hz", "low-pass cutoff on the current, Hz", &o.config.cutoff_hz);
  flags.AddInt("median", "running median on the raw current, samples (odd; 1 = off)",
               &o.config.median_samples);
  flags.AddDouble("rate",
                  "rate of the detector's time grid, Hz: the log's nominal sample rate; rows "
                  "are placed by their t_s whatever it is (0: 1 / the median t_s interval)",
                  &o.rate_hz);
  flags.AddDouble("max-gap-s",
                  "longest interval between rows interpolated across, s; a longer gap restarts "
                  "the motion",
                  &o.config.max_gap_s);
  flags.AddDouble("motion-threshold", "|velocity| above this is motion, rad/s",
                  &o.config.motion_threshold_rad_s);
  flags.AddDouble("min-sigma", "floor on sigma, mA/s", &o.config.min_sigma_ma_s);
  flags.AddBool("ignore-direction", "do not flip the slope's sign for negative velocity",
                &o.ignore_direction);
  flags.AddString("log-level", "trace | debug | info | warn | error | off", &o.log_level);
  flags.AddBool("help", "print this help and exit", &o.help);
  flags.AddBool("version", "print the version and exit", &o.version);
}

}  // namespace

int main(int argc, char** argv) {
  namespace detection = tentacle::detection;
  const std::string usage_summary =
      "Runs the contact detector over a motor log and prints one row per detected contact:\n"
      "t_s,slope,threshold (s, mA/s, mA/s); with --json also mean and std of the baseline.\n"
      "The defaults are the rig's (ContactDetectorConfig, shown below); --paper-rule and\n"
      "--config FILE change them, and the other flags override both.";

  // Two passes over the same command line: the first finds --config and --paper-rule, the
  // second lays the flags over the base they give, so a flag overrides the file.
  Options first;
  tentacle::app::Flags first_flags;
  AddFlags(first_flags, first);
  if (std::string error = first_flags.Parse(argc, argv); !error.empty()) {
    std::fprintf(stderr, "%s: %s\n", kProgram, error.c_str());
    return kExitBadFlags;
  }
  if (first.help) {
    std::printf("%s", first_flags.Usage(kProgram, usage_summary).c_str());
    return 0;
  }
  if (first.version) {
    std::printf("%s %s\n", kProgram, tentacle::app::Version().c_str());
    return 0;
  }
  const auto level = spdlog::level::from_str(first.log_level);
  if (level == spdlog::level::off && first.log_level != "off") {
    std::fprintf(stderr, "%s: --log-level: '%s' is not a log level\n", kProgram,
                 first.log_level.c_str());
    return kExitBadFlags;
  }
  tentacle::app::InitLogging("detect", first.log_level);

  Options o;
  o.config = first.paper_rule ? detection::PaperRule() : detection::ContactDetectorConfig{};
  if (!first.config_path.empty()) {
    try {
      o.config = detection::LoadContactDetectorConfig(first.config_path, o.config);
    } catch (const std::exception& e) {
      spdlog::error("{}", tentacle::config::InFile(first.config_path, e.what()));
      return kExitBadFlags;
    }
  }
  tentacle::app::Flags flags;
  AddFlags(flags, o);
  if (std::string error = flags.Parse(argc, argv); !error.empty()) {
    spdlog::error("{}", error);  // not expected: the first pass accepted the same line
    return kExitBadFlags;
  }
  detection::ContactDetectorConfig& config = o.config;
  if (o.input.empty()) {
    spdlog::error("--input is required (a CSV file, or '-' for stdin)");
    return kExitBadFlags;
  }
  if (o.rate_hz < 0.0) {
    spdlog::error("--rate {} is negative (0 derives it from t_s)", o.rate_hz);
    return kExitBadFlags;
  }
  if (o.compensate && o.no_compensate) {
    spdlog::error("--compensate-motion and --no-compensate-motion exclude each other");
    return kExitBadFlags;
  }
  if (o.compensate) config.motion_compensation = true;
  if (o.no_compensate) config.motion_compensation = false;
  if (o.ignore_direction) config.directional = false;

  try {
    const detection::MotorLog log = detection::ReadMotorLogCsv(o.input);
    const std::string source = o.input == "-" ? "<stdin>" : o.input;
    if (o.rate_hz > 0.0) config.sample_rate_hz = o.rate_hz;
    if (o.rate_hz == 0.0 || log.rows.size() >= 2) {
      const detection::SampleTiming timing = detection::EstimateTiming(log, source);
      if (o.rate_hz == 0.0) config.sample_rate_hz = timing.rate_hz;
      if (timing.irregular_intervals > 0) {
        spdlog::warn(
            "{}: {} intervals are more than 50 % off the median {:.6f} s (longest {:.6f} s); "
            "they are handled by time: each row is placed by its t_s on the {:.3f} Hz grid, "
            "and a gap over {} s restarts the motion",
            source, timing.irregular_intervals, timing.median_dt_s, timing.max_dt_s,
            config.sample_rate_hz, config.max_gap_s);
      }
    }
    if (std::string error = detection::ValidateConfig(config); !error.empty()) {
      spdlog::error("bad setting ({}): {}", FlagOf(error), error);
      return kExitBadFlags;
    }
    if (!log.has_velocity) {
      if (o.compensate) {
        spdlog::error("{}: --compensate-motion needs a velocity column", source);
        return kExitBadInput;
      }
      if (config.motion_compensation) {
        // A constant velocity gives the fit nothing to explain: say it is the plain rule.
        spdlog::info("{}: no velocity column; motion compensation off", source);
        config.motion_compensation = false;
      }
      spdlog::info("{}: no velocity column; the whole log is one motion", source);
    }
    detection::LogRunSummary summary;
    const auto detections = detection::DetectInLog(log, config, &summary);
    spdlog::info("{}: {} rows on a {:.3f} Hz grid, {} motion(s), {} detection(s)", source,
                 log.rows.size(), config.sample_rate_hz, summary.motions, detections.size());
    if (summary.gaps > 0) {
      spdlog::warn("{}: {} gap(s) longer than {} s restarted the detector", source, summary.gaps,
                   config.max_gap_s);
    }
    if (summary.armed_motions == 0) {
      // The usual reason for an empty result on a short log; say so rather than stay silent.
      spdlog::warn(
          "{}: no motion lasted the settling plus baseline time ({} s + {} s), so the "
          "detector was never armed",
          source, config.settle_s, config.baseline_s);
    }
    const std::string text = o.json ? FormatJson(detections) : FormatCsv(detections);
    if (o.output == "-") {
      std::cout << text << std::flush;
      if (!std::cout) {
        spdlog::error("writing to stdout failed");
        return kExitBadInput;
      }
    } else {
      std::ofstream out(o.output);
      if (!(out << text) || !out.flush()) {
        spdlog::error("{}: cannot be written", o.output);
        return kExitBadInput;
      }
    }
  } catch (const detection::MotorLogError& e) {
    spdlog::error("{}", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    // Not expected (the config was validated); report it instead of terminating.
    spdlog::error("{}", e.what());
    return kExitBadInput;
  }
  return 0;
}
