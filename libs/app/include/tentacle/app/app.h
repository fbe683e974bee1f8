// The skeleton every Tentacle executable shares: the same flags, the same log format, the same
// SIGINT/SIGTERM handling, so a user who knows one knows all.
//
//   tentacle::app::App app("tentacle-demo", "Publishes a synthetic EMG stream.");
//   app.flags().AddInt("rate", "publication rate, Hz", &rate_hz);
//   if (auto code = app.Parse(argc, argv)) return *code;   // --help, --version, bad flags
//   tentacle::transport::Node node(app.NodeOptions());
//   while (!app.StopRequested()) { ... app.WaitFor(1ms); }
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tentacle/transport/node.h"

namespace tentacle::app {

/// A small, strict command-line parser: `--name value` or `--name=value`; unknown flags, missing
/// values and malformed numbers are errors that name the flag.
class Flags {
 public:
  void AddString(const std::string& name, const std::string& help, std::string* target);
  void AddInt(const std::string& name, const std::string& help, int* target);
  void AddDouble(const std::string& name, const std::string& help, double* target);
  void AddBool(const std::string& name, const std::string& help, bool* target);  ///< a switch
  /// Remaining non-flag arguments are collected here (otherwise they are an error).
  void AllowPositional(const std::string& name, const std::string& help,
                       std::vector<std::string>* target);

  /// Parses argv[1..]; returns an empty string on success, otherwise the error.
  std::string Parse(int argc, const char* const* argv);
  std::string Usage(const std::string& program, const std::string& summary) const;

 private:
  struct Flag {
    std::string name, help, kind;
    std::function<std::string(const std::string&)> set;  // returns error or ""
    std::string default_text;
  };
  std::vector<Flag> flags_;
  std::string positional_name_, positional_help_;
  std::vector<std::string>* positional_ = nullptr;
};

class App {
 public:
  App(std::string program, std::string summary);
  ~App();

  Flags& flags() { return flags_; }

  /// Declares that the program runs in real time (docs/realtime.md): adds --rt-priority with
  /// `default_priority` for its hot loop; Parse() then puts the process under SCHED_FIFO before
  /// any DDS thread exists, at that priority when the program has no loop of its own (its hot
  /// path runs in Fast DDS's listeners) or kTransportBelowLoop below it when it has one
  /// (`has_loop`, entered with EnterLoopRealtime()). Call before Parse().
  void UseRealtime(int default_priority, bool has_loop);
  /// Puts the calling thread, the program's hot loop, at its --rt-priority (see UseRealtime).
  void EnterLoopRealtime(const std::string& loop) const;

  /// Parses the command line, sets up logging and the signal handling. Returns an exit code when
  /// the program should end now (--help, --version: 0; a bad flag: 2), std::nullopt otherwise.
  std::optional<int> Parse(int argc, const char* const* argv);

  /// Node options from --name, --domain, --transport, --qos-profiles.
  transport::NodeOptions NodeOptions() const;

  const std::string& name() const { return name_; }
  const std::string& config_path() const { return config_; }
  bool StopRequested() const;
  /// Sleeps up to `timeout`, returning early (true) when a stop was requested.
  bool WaitFor(std::chrono::nanoseconds timeout) const;
  /// Asks the program to stop as if SIGTERM arrived.
  void RequestStop();

 private:
  std::string program_, summary_;
  Flags flags_;
  std::string name_;
  int domain_ = -1;
  std::string transport_;
  std::string profiles_;
  std::string log_level_ = "info";
  std::string config_;
  bool help_ = false;
  bool version_ = false;
  bool realtime_ = false;
  bool realtime_loop_ = false;
  int rt_priority_ = 0;
};

/// Sets the one log format of every Tentacle process on the default spdlog logger.
void InitLogging(const std::string& name, const std::string& level);

std::string Version();

}  // namespace tentacle::app
