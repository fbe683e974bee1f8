// The one sequence every service runs, so that no service's main repeats it (the Fast DDS
// examples' skeleton):
//
//   1. parse the command line            a bad flag: exit 2
//   2. load --config (Protobuf text;     an unknown field, a NaN, a value out of range: exit 2,
//      defaults without one), validate   one error naming the file and the field
//   3. create the node, construct the    any exception: exit 1, logged
//      service, run it until SIGINT or
//      SIGTERM
//   4. destroy the service, then the     exit 0
//      node (a clean stop)
//
// A bad config shares the command line's exit status: it is part of how the service was started
// and nothing ran yet (tests/integration/service_cli_test.cc holds every service to it).
//
//   int main(int argc, char** argv) {
//     tentacle::app::App app("tentacle-detection", "Contact events from the current slope.");
//     app.UseRealtime(60, /*has_loop=*/false);
//     return tentacle::app::RunService<DetectionService, config::DetectionServiceConfig>(
//         app, argc, argv, [](config::DetectionServiceConfig& c) { /* throw naming the field */ });
//   }
//
// The service is constructed from (App&, const Config&, transport::Node&) or (const Config&,
// transport::Node&); one without a config file from (App&, transport::Node&, its options). A
// service with a `void Run()` runs in it and returns from it once app.StopRequested() (or when it
// is done); one without (its work happens in the node's listeners) lives until the stop is
// requested. A service whose Run() returns an int exits with it (the session's verdict).
#pragma once

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>

#include <spdlog/spdlog.h>

#include "tentacle/app/app.h"

namespace google::protobuf {
class Message;
}

namespace tentacle::app {

/// Exit status of a service whose config file cannot be read or is invalid.
inline constexpr int kExitBadConfig = kExitUsage;

/// Fills `config` from app.config_path() (keeps its defaults when no --config was given), then
/// runs `validate` (which throws, naming the field). On any error logs it, prefixed with the
/// file, and returns kExitBadConfig.
std::optional<int> LoadConfig(const App& app, google::protobuf::Message& config,
                              const std::function<void()>& validate);

/// Creates the node from app.NodeOptions(), calls `serve` with it, and ends the node; an
/// exception from either is logged and gives kExitFailure, else what `serve` returned.
int RunWithNode(App& app, const std::function<int(transport::Node&)>& serve);

namespace internal {

template <typename Service, typename = void>
struct HasRun : std::false_type {};
template <typename Service>
struct HasRun<Service, std::void_t<decltype(std::declval<Service&>().Run())>> : std::true_type {};

template <typename Service>
int Serve(App& app, Service& service) {
  if constexpr (HasRun<Service>::value) {
    if constexpr (std::is_same_v<decltype(service.Run()), int>) {
      return service.Run();
    } else {
      service.Run();
    }
  } else {
    while (!app.WaitFor(std::chrono::milliseconds(200))) {
    }
  }
  return 0;
}

}  // namespace internal

/// Parses the command line, loads and validates the config, then runs Service (see above).
/// `validate` may also apply flags to the config (a --device that overrides the file's).
template <typename Service, typename Config>
int RunService(App& app, int argc, const char* const* argv,
               const std::function<void(Config&)>& validate = {}) {
  if (auto code = app.Parse(argc, argv)) return *code;
  Config config;
  if (auto code = LoadConfig(app, config, [&] {
        if (validate) validate(config);
      })) {
    return *code;
  }
  return RunWithNode(app, [&](transport::Node& node) {
    if constexpr (std::is_constructible_v<Service, App&, const Config&, transport::Node&>) {
      Service service(app, config, node);
      return internal::Serve(app, service);
    } else {
      Service service(config, node);
      return internal::Serve(app, service);
    }
  });
}

/// The same for a service without a config file, constructed from (App&, transport::Node&,
/// const Args&...) (its parsed flags, say). `check_flags` (may be empty) returns why the parsed
/// flags are impossible ("" when they are fine): logged, exit kExitUsage.
template <typename Service, typename... Args>
int RunServiceWithoutConfig(App& app, int argc, const char* const* argv,
                            const std::function<std::string()>& check_flags, const Args&... args) {
  if (auto code = app.Parse(argc, argv)) return *code;
  if (check_flags) {
    if (const std::string problem = check_flags(); !problem.empty()) {
      spdlog::error("{}", problem);
      return kExitUsage;
    }
  }
  return RunWithNode(app, [&](transport::Node& node) {
    Service service(app, node, args...);
    return internal::Serve(app, service);
  });
}

}  // namespace tentacle::app
