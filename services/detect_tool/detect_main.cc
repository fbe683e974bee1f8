// tentacle-detect: the contact detector run offline over a motor log, for labs checking it on
// their own recordings. Reads CSV with a header naming t_s (s) and current_ma (mA), optionally
// velocity (rad/s; without it the whole log is one motion), in any column order; writes one row
// per detection (t_s,slope,threshold; slopes in mA/s) as CSV, or a JSON array with --json. Bad
// input is an error on stderr naming the file and line, and a non-zero exit.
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

#include "tentacle/app/app.h"
#include "tentacle/detection/contact_detector.h"
#include "tentacle/detection/motor_log.h"

namespace {

constexpr const char* kProgram = "tentacle-detect";
constexpr int kExitBadInput = 1;
constexpr int kExitBadFlags = 2;

// The flag that sets the config field an error message starts with.
std::string FlagOf(const std::string& error) {
  static constexpr std::array<std::pair<const char*, const char*>, 9> kFields = {{
      {"sample_rate_hz", "--rate"},
      {"cutoff_hz", "--cutoff-hz"},
      {"median_samples", "--median"},
      {"settle_s", "--settle-s"},
      {"baseline_s", "--baseline-s"},
      {"k", "--k"},
      {"consecutive", "--consecutive"},
      {"motion_threshold_rad_s", "--motion-threshold"},
      {"min_sigma_ma_s", "--min-sigma"},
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

}  // namespace

int main(int argc, char** argv) {
  namespace detection = tentacle::detection;
  detection::ContactDetectorConfig config;
  std::string input;
  std::string output = "-";
  bool json = false;
  bool help = false;
  bool version = false;
  bool ignore_direction = false;
  double rate_hz = 0.0;
  std::string log_level = "warn";

  tentacle::app::Flags flags;
  flags.AddString("input",
                  "motor log, CSV with t_s, current_ma[, velocity[, present_velocity]] ('-': stdin)",
                  &input);
  flags.AddString("output", "where the detections go ('-': stdout)", &output);
  flags.AddBool("json", "write a JSON array of objects instead of CSV", &json);
  flags.AddDouble("k", "threshold = mu + k sigma of the baseline slope", &config.k);
  flags.AddInt("consecutive", "contact after more than this many samples above the threshold",
               &config.consecutive);
  flags.AddDouble("baseline-s", "baseline window, s", &config.baseline_s);
  flags.AddDouble("settle-s", "time after motion start before the baseline, s", &config.settle_s);
  flags.AddBool("robust", "median and 1.4826 MAD for the baseline instead of mean and std",
                &config.robust);
  flags.AddBool("compensate-motion",
                "fit friction and inertia from the present velocity (or the velocity) over the "
                "baseline and compare the residual slope (needs a velocity column)",
                &config.motion_compensation);
  flags.AddDouble("cutoff-hz", "low-pass cutoff on the current, Hz", &config.cutoff_hz);
  flags.AddInt("median", "running median on the raw current, samples (odd; 1 = off)",
               &config.median_samples);
  flags.AddDouble("rate", "sample rate, Hz (0: from the median t_s interval)", &rate_hz);
  flags.AddDouble("motion-threshold", "|velocity| above this is motion, rad/s",
                  &config.motion_threshold_rad_s);
  flags.AddDouble("min-sigma", "floor on sigma, mA/s", &config.min_sigma_ma_s);
  flags.AddBool("ignore-direction", "do not flip the slope's sign for negative velocity",
                &ignore_direction);
  flags.AddString("log-level", "trace | debug | info | warn | error | off", &log_level);
  flags.AddBool("help", "print this help and exit", &help);
  flags.AddBool("version", "print the version and exit", &version);

  const std::string usage_summary =
      "Runs the contact detector over a motor log and prints one row per detected contact:\n"
      "t_s,slope,threshold (s, mA/s, mA/s); with --json also mean and std of the baseline.";
  if (std::string error = flags.Parse(argc, argv); !error.empty()) {
    std::fprintf(stderr, "%s: %s\n", kProgram, error.c_str());
    return kExitBadFlags;
  }
  if (help) {
    std::printf("%s", flags.Usage(kProgram, usage_summary).c_str());
    return 0;
  }
  if (version) {
    std::printf("%s %s\n", kProgram, tentacle::app::Version().c_str());
    return 0;
  }
  const auto level = spdlog::level::from_str(log_level);
  if (level == spdlog::level::off && log_level != "off") {
    std::fprintf(stderr, "%s: --log-level: '%s' is not a log level\n", kProgram, log_level.c_str());
    return kExitBadFlags;
  }
  tentacle::app::InitLogging("detect", log_level);
  if (input.empty()) {
    spdlog::error("--input is required (a CSV file, or '-' for stdin)");
    return kExitBadFlags;
  }
  if (rate_hz < 0.0) {
    spdlog::error("--rate {} is negative (0 derives it from t_s)", rate_hz);
    return kExitBadFlags;
  }
  config.directional = !ignore_direction;

  try {
    const detection::MotorLog log = detection::ReadMotorLogCsv(input);
    const std::string source = input == "-" ? "<stdin>" : input;
    if (rate_hz > 0.0) {
      config.sample_rate_hz = rate_hz;
    } else {
      const detection::SampleTiming timing = detection::EstimateTiming(log, source);
      config.sample_rate_hz = timing.rate_hz;
      if (timing.irregular_intervals > 0) {
        spdlog::warn(
            "{}: {} intervals are more than 50 % off the median {:.6f} s (longest "
            "{:.6f} s); durations are counted in samples at {:.3f} Hz",
            source, timing.irregular_intervals, timing.median_dt_s, timing.max_dt_s,
            timing.rate_hz);
      }
    }
    if (std::string error = detection::ValidateConfig(config); !error.empty()) {
      spdlog::error("bad setting ({}): {}", FlagOf(error), error);
      return kExitBadFlags;
    }
    if (!log.has_velocity) {
      if (config.motion_compensation) {
        spdlog::error("{}: --compensate-motion needs a velocity column", source);
        return kExitBadInput;
      }
      spdlog::info("{}: no velocity column; the whole log is one motion", source);
    }
    detection::LogRunSummary summary;
    const auto detections = detection::DetectInLog(log, config, &summary);
    spdlog::info("{}: {} rows at {:.3f} Hz, {} motion(s), {} detection(s)", source, log.rows.size(),
                 config.sample_rate_hz, summary.motions, detections.size());
    if (summary.armed_motions == 0) {
      // The usual reason for an empty result on a short log; say so rather than stay silent.
      spdlog::warn(
          "{}: no motion lasted the settling plus baseline time ({} s + {} s), so the "
          "detector was never armed",
          source, config.settle_s, config.baseline_s);
    }
    const std::string text = json ? FormatJson(detections) : FormatCsv(detections);
    if (output == "-") {
      std::cout << text << std::flush;
      if (!std::cout) {
        spdlog::error("writing to stdout failed");
        return kExitBadInput;
      }
    } else {
      std::ofstream out(output);
      if (!(out << text) || !out.flush()) {
        spdlog::error("{}: cannot be written", output);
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
