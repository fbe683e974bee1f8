// tentacle-emg: runs the EMG chain (tentacle::emg::EmgChain, the code and defaults a live service
// uses) over a recording and writes CSV: t_s,raw,filtered,envelope, plus activation (through
// tentacle::calibration::ActivationMap, as the controller maps it) when a calibration profile is
// given. The input is read and checked completely before anything is
// written, and a file output is written to a temporary file that is renamed into place only when
// complete, so a failed run never leaves a plausible-looking partial CSV behind.
//
// Exit codes: 0 done; 1 bad or unreadable input (recording, calibration) or a write error;
// 2 bad command line (unknown flag, impossible filter design, missing or contradicting rate).
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "tentacle/app/cli.h"
#include "tentacle/calibration/activation_map.h"
#include "tentacle/config/calibration.pb.h"
#include "tentacle/config/text_config.h"
#include "tentacle/emg/emg_chain.h"
#include "tentacle/emg/recording_reader.h"

namespace {

constexpr const char* kProgram = "tentacle-emg";
constexpr const char* kSummary =
    "Runs the EMG chain (centring, Butterworth band-pass, mains notch, rectification, envelope)\n"
    "over a recording and writes CSV: t_s,raw,filtered,envelope[,activation].\n"
    "Exit codes: 0 done, 1 bad input or write error, 2 bad command line.";
constexpr int kExitInput = 1;
constexpr int kExitUsage = 2;
// A rate given with --rate may differ this much (relative) from the one the file states.
constexpr double kRateTolerance = 1e-3;

struct Options {
  std::string input;
  std::string output = "-";
  std::string format = "auto";
  double rate_hz = 0.0;
  std::string calibration;
  std::string envelope;
  bool no_notch = false;
};

int Fail(int code, const std::string& message) {
  std::fprintf(stderr, "%s: %s\n", kProgram, message.c_str());
  return code;
}

// Writes to stdout, or to a temporary file beside `path` that Commit() renames onto it.
class Output {
 public:
  explicit Output(std::string path) : path_(std::move(path)) {}
  ~Output() {
    if (file_ != nullptr && file_ != stdout) std::fclose(file_);
    if (!temp_path_.empty()) std::remove(temp_path_.c_str());
  }
  Output(const Output&) = delete;
  Output& operator=(const Output&) = delete;

  std::string Open() {
    if (path_ == "-") {
      file_ = stdout;
      return {};
    }
    std::string pattern = path_ + ".tmp.XXXXXX";
    const int fd = mkstemp(pattern.data());
    if (fd < 0) return path_ + ": cannot create a temporary file: " + std::strerror(errno);
    temp_path_ = pattern;
    // mkstemp creates 0600; give the result the permissions of an ordinary new file.
    const mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, 0666 & ~mask);
    file_ = fdopen(fd, "w");
    if (file_ == nullptr) {
      close(fd);
      return path_ + ": cannot open the temporary file: " + std::strerror(errno);
    }
    return {};
  }

  std::FILE* file() const { return file_; }

  std::string Commit() {
    const std::string name = path_ == "-" ? "stdout" : path_;
    if (std::fflush(file_) != 0 || std::ferror(file_) != 0) {
      return name + ": write failed: " + std::strerror(errno);
    }
    if (file_ == stdout) return {};
    if (fsync(fileno(file_)) != 0 || std::fclose(file_) != 0) {
      file_ = nullptr;
      return name + ": write failed: " + std::strerror(errno);
    }
    file_ = nullptr;
    if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
      return name + ": cannot rename the temporary file into place: " + std::strerror(errno);
    }
    temp_path_.clear();
    return {};
  }

 private:
  std::string path_;
  std::string temp_path_;
  std::FILE* file_ = nullptr;
};

std::string Number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

// The activation map of a calibration profile, the one the live controller uses; throws
// std::runtime_error naming the file.
tentacle::calibration::ActivationMap LoadActivationMap(const std::string& path,
                                                       double sample_rate_hz) {
  tentacle::config::CalibrationProfile profile;
  tentacle::config::LoadTextFile(path, profile);
  tentacle::calibration::ActivationMap map;
  try {
    map = tentacle::calibration::ActivationMap::FromProfile(profile);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  if (std::fabs(profile.sample_rate_hz() - sample_rate_hz) > kRateTolerance * sample_rate_hz) {
    spdlog::warn("{}: levels were measured at {} Hz, the recording is at {} Hz", path,
                 profile.sample_rate_hz(), sample_rate_hz);
  }
  return map;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  tentacle::emg::EmgChainConfig chain;
  int highpass_order = chain.highpass_order;
  int lowpass_order = chain.lowpass_order;
  int notch_harmonics = chain.notch_harmonics;
  int envelope_order = chain.envelope_lowpass_order;
  options.envelope = tentacle::emg::ToString(chain.envelope);

  tentacle::app::Cli cli(kProgram, kSummary);
  tentacle::app::Flags& flags = cli.flags();
  flags.AddString("input", "recording: CSV (value or time,value) or Simple Text Format",
                  &options.input);
  flags.AddString("output", "CSV to write, '-' for stdout", &options.output);
  flags.AddString("format", "auto | csv | stf (auto: stf when line 1 is '# Simple Text Format')",
                  &options.format);
  flags.AddDouble("rate", "sample rate, Hz, when the file does not state it (0: from the file)",
                  &options.rate_hz);
  flags.AddString("calibration", "CalibrationProfile text file; adds the activation column",
                  &options.calibration);
  flags.AddDouble("centring-s", "time constant of the centring mean, s",
                  &chain.centring_time_constant_s);
  flags.AddDouble("highpass-hz", "high-pass -3 dB frequency, Hz", &chain.highpass_hz);
  flags.AddInt("highpass-order", "high-pass Butterworth order, 1..8", &highpass_order);
  flags.AddDouble("lowpass-hz", "low-pass -3 dB frequency, Hz", &chain.lowpass_hz);
  flags.AddInt("lowpass-order", "low-pass Butterworth order, 1..8", &lowpass_order);
  flags.AddDouble("notch-hz", "mains notch frequency, Hz (60 or 50)", &chain.notch_hz);
  flags.AddDouble("notch-q", "notch quality factor, notch-hz / -3 dB bandwidth", &chain.notch_q);
  flags.AddInt("notch-harmonics", "notches at 1..N times notch-hz", &notch_harmonics);
  flags.AddBool("no-notch", "no mains notch", &options.no_notch);
  flags.AddString("envelope", "lowpass | rms", &options.envelope);
  flags.AddDouble("envelope-hz", "low-pass envelope cut-off, Hz", &chain.envelope_lowpass_hz);
  flags.AddInt("envelope-order", "low-pass envelope Butterworth order, 1..8", &envelope_order);
  flags.AddDouble("rms-window-ms", "moving-RMS envelope window, ms", &chain.envelope_rms_window_ms);
  if (auto code = cli.Parse(argc, argv)) return *code;
  if (options.input.empty()) return Fail(kExitUsage, "--input is required (see --help)");
  const auto format = tentacle::emg::ParseRecordingFormat(options.format);
  if (!format) return Fail(kExitUsage, "--format: '" + options.format + "' is not auto|csv|stf");
  const auto envelope = tentacle::emg::ParseEnvelopeKind(options.envelope);
  if (!envelope) {
    return Fail(kExitUsage, "--envelope: '" + options.envelope + "' is not lowpass|rms");
  }
  if (options.rate_hz < 0.0) {
    return Fail(kExitUsage, "--rate must be positive (or 0: from the file)");
  }

  // Everything is read and checked before the output is touched.
  tentacle::emg::Recording recording;
  try {
    recording = tentacle::emg::ReadRecording(options.input, *format);
  } catch (const tentacle::emg::RecordingError& e) {
    return Fail(kExitInput, e.what());
  }
  double rate_hz = recording.sample_rate_hz;
  if (rate_hz > 0.0 && options.rate_hz > 0.0 &&
      std::fabs(options.rate_hz - rate_hz) > kRateTolerance * rate_hz) {
    return Fail(kExitUsage, "--rate " + Number(options.rate_hz) + " contradicts the " +
                                Number(rate_hz) + " Hz " + options.input + " states (" +
                                recording.rate_origin + ")");
  }
  if (rate_hz <= 0.0) rate_hz = options.rate_hz;
  if (rate_hz <= 0.0) {
    return Fail(kExitUsage, options.input + " does not state its sample rate; give --rate");
  }

  chain.sample_rate_hz = rate_hz;
  chain.highpass_order = highpass_order;
  chain.lowpass_order = lowpass_order;
  chain.notch_harmonics = notch_harmonics;
  chain.notch_enabled = !options.no_notch;
  chain.envelope = *envelope;
  chain.envelope_lowpass_order = envelope_order;
  std::optional<tentacle::emg::EmgChain> emg;
  try {
    emg.emplace(chain);
  } catch (const std::invalid_argument& e) {
    return Fail(kExitUsage, e.what());
  }

  std::optional<tentacle::calibration::ActivationMap> activation;
  if (!options.calibration.empty()) {
    try {
      activation = LoadActivationMap(options.calibration, rate_hz);
    } catch (const std::exception& e) {
      return Fail(kExitInput, e.what());
    }
  }

  Output output(options.output);
  if (std::string error = output.Open(); !error.empty()) return Fail(kExitInput, error);
  std::FILE* out = output.file();
  std::fputs(activation ? "t_s,raw,filtered,envelope,activation\n" : "t_s,raw,filtered,envelope\n",
             out);
  const bool has_times = !recording.times_s.empty();
  for (std::size_t i = 0; i < recording.samples.size(); ++i) {
    const double raw = recording.samples[i];
    const tentacle::emg::EmgSample s = emg->Process(raw);
    const double t_s = has_times ? recording.times_s[i] : static_cast<double>(i) / rate_hz;
    if (activation) {
      std::fprintf(out, "%.6f,%.10g,%.9g,%.9g,%.6f\n", t_s, raw, s.filtered, s.envelope,
                   static_cast<double>(activation->Map(static_cast<float>(s.envelope))));
    } else {
      std::fprintf(out, "%.6f,%.10g,%.9g,%.9g\n", t_s, raw, s.filtered, s.envelope);
    }
  }
  if (std::string error = output.Commit(); !error.empty()) return Fail(kExitInput, error);
  spdlog::info("{} samples at {} Hz from {} ({}); envelope {}; wrote {}", recording.samples.size(),
               rate_hz, options.input, tentacle::emg::ToString(recording.format),
               tentacle::emg::ToString(chain.envelope),
               options.output == "-" ? "stdout" : options.output);
  return 0;
}
