// The command line of every Tentacle service: the middleware-free Cli (cli.h: --log-level,
// --help, --version, real time) plus the DDS flags (--name, --domain, --transport,
// --qos-profiles), --config and the SIGINT/SIGTERM stop request. A service's main hands it to
// RunService (service.h), which does the rest of the sequence every service shares.
//
//   tentacle::app::App app("tentacle-demo", "Publishes a synthetic EMG stream.");
//   app.flags().AddInt("rate", "publication rate, Hz", &rate_hz);
//   if (auto code = app.Parse(argc, argv)) return *code;   // --help, --version, bad flags
//   tentacle::transport::Node node(app.NodeOptions());
//   while (!app.StopRequested()) { ... app.WaitFor(1ms); }
#pragma once

#include <chrono>
#include <optional>
#include <string>

#include "tentacle/app/cli.h"
#include "tentacle/app/flags.h"
#include "tentacle/transport/node.h"

namespace tentacle::app {

class App : public Cli {
 public:
  App(std::string program, std::string summary);
  ~App() override;

  /// Cli::Parse, then the stop-signal thread (stop_signal.h) before any DDS thread exists.
  std::optional<int> Parse(int argc, const char* const* argv);

  /// Node options from --name, --domain, --transport, --qos-profiles.
  transport::NodeOptions NodeOptions() const;
  /// Whether the node reports its own health (the monitor, which shows the others, does not).
  void set_publish_health(bool publish) { publish_health_ = publish; }
  /// The node's name when no --name is given, for a stand-in that takes the name of the service
  /// it replaces (the log keeps the program's name).
  void set_default_node_name(std::string name) { default_node_name_ = std::move(name); }

  const std::string& config_path() const { return config_; }
  bool StopRequested() const;
  /// Sleeps up to `timeout`, returning early (true) when a stop was requested.
  bool WaitFor(std::chrono::nanoseconds timeout) const;
  /// Asks the program to stop as if SIGTERM arrived.
  void RequestStop();

 private:
  int domain_ = -1;
  std::string transport_;
  std::string profiles_;
  std::string security_dir_, security_identity_;
  std::string config_;
  bool publish_health_ = true;
  std::string program_name_;  // name() before --name is parsed
  std::string default_node_name_;
};

}  // namespace tentacle::app
