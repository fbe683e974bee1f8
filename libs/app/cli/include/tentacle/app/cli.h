// The command line every Tentacle executable shares, without any middleware: --log-level, --help
// and --version, the one log format, and the program's real-time set-up. The offline tools and
// the simulators use it directly; services use tentacle::app::App (app.h), which adds the DDS
// flags on top.
//
//   tentacle::app::Cli cli("tentacle-emg", "The EMG chain over a recording, offline.");
//   cli.flags().AddString("input", "recording to read", &input);
//   if (auto code = cli.Parse(argc, argv)) return *code;   // --help, --version: 0; bad flag: 2
//   if (input.empty()) return cli.UsageError("--input is required");
#pragma once

#include <optional>
#include <string>

#include "tentacle/app/flags.h"

namespace tentacle::app {

/// Exit status of a program whose command line is wrong (bad flag, missing or impossible value).
inline constexpr int kExitUsage = 2;
/// Exit status of a program that could not do its work (bad input file, runtime failure).
inline constexpr int kExitFailure = 1;

class Cli {
 public:
  /// `program` is the executable's name ("tentacle-sim-emg"); the log name is the program without
  /// its "tentacle-" prefix unless a subclass sets another.
  Cli(std::string program, std::string summary);
  virtual ~Cli();
  Cli(const Cli&) = delete;
  Cli& operator=(const Cli&) = delete;

  Flags& flags() { return flags_; }

  /// Declares that the program runs in real time (docs/realtime.md): adds --rt-priority with
  /// `default_priority` for its hot loop; Parse() then puts the process under SCHED_FIFO before
  /// any other thread exists, at that priority when the program has no loop of its own (its hot
  /// path runs in library threads) or kTransportBelowLoop below it when it has one (`has_loop`,
  /// entered with EnterLoopRealtime()). Call before Parse().
  void UseRealtime(int default_priority, bool has_loop);
  /// Puts the calling thread, the program's hot loop, at its --rt-priority (see UseRealtime).
  void EnterLoopRealtime(const std::string& loop) const;

  /// Parses the command line and sets up logging (and real time, see UseRealtime). Returns an
  /// exit code when the program should end now (--help, --version: 0; a bad flag: kExitUsage),
  /// std::nullopt otherwise.
  std::optional<int> Parse(int argc, const char* const* argv);

  /// Prints "program: `error`" on stderr and returns kExitUsage, for checks after Parse().
  int UsageError(const std::string& error) const;

  const std::string& program() const { return program_; }
  /// The name in every log line of the process.
  const std::string& name() const { return name_; }

 protected:
  std::string name_;

 private:
  std::string program_, summary_;
  Flags flags_;
  std::string log_level_ = "info";
  bool help_ = false;
  bool version_ = false;
  bool realtime_ = false;
  bool realtime_loop_ = false;
  int rt_priority_ = 0;
};

/// Sets the one log format of every Tentacle process on the default spdlog logger.
void InitLogging(const std::string& name, const std::string& level);

/// "" when `level` is a log level spdlog knows, else the error naming --log-level.
std::string CheckLogLevel(const std::string& level);

std::string Version();

}  // namespace tentacle::app
