// The DDS flags and the stop request of every service.
#include "tentacle/app/app.h"

#include "tentacle/app/stop_signal.h"

namespace tentacle::app {

App::App(std::string program, std::string summary)
    : Cli(std::move(program), std::move(summary)), program_name_(name()) {
  flags().AddString("name", "process name on the domain (source id of its samples)", &name_);
  flags().AddInt("domain", "DDS domain id, 0..232 (default: $TENTACLE_DOMAIN or 0)", &domain_);
  flags().AddString("transport",
                    "local | shm | loopback | udp (default: $TENTACLE_TRANSPORT or local)",
                    &transport_);
  flags().AddString("qos-profiles",
                    "Fast DDS XML profiles (default: $FASTRTPS_DEFAULT_PROFILES_FILE)", &profiles_);
  flags().AddString("config", "configuration file (Protobuf text format)", &config_);
  flags().AddString("security",
                    "DDS Security folder (tentaclectl security init; default: "
                    "$TENTACLE_SECURITY, else unsecured)",
                    &security_dir_);
  flags().AddString("identity",
                    "identity in the security folder (default: $TENTACLE_SECURITY_IDENTITY, else "
                    "the process name)",
                    &security_identity_);
}

App::~App() = default;

std::optional<int> App::Parse(int argc, const char* const* argv) {
  if (auto code = Cli::Parse(argc, argv)) return code;
  WatchStopSignals();
  return std::nullopt;
}

transport::NodeOptions App::NodeOptions() const {
  transport::NodeOptions options;
  options.name =
      !default_node_name_.empty() && name() == program_name_ ? default_node_name_ : name();
  options.domain_id = domain_;
  options.transport = transport_;
  options.profiles_file = profiles_;
  options.publish_health = publish_health_;
  options.security_dir = security_dir_;
  options.security_identity = security_identity_;
  return options;
}

bool App::StopRequested() const { return app::StopRequested(); }

bool App::WaitFor(std::chrono::nanoseconds timeout) const { return WaitForStop(timeout); }

void App::RequestStop() { app::RequestStop(); }

}  // namespace tentacle::app
