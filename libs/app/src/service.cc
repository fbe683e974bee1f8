// Config loading and the node's lifetime for RunService.
#include "tentacle/app/service.h"

#include <exception>

#include <spdlog/spdlog.h>

#include "tentacle/config/text_config.h"

namespace tentacle::app {

std::optional<int> LoadConfig(const App& app, google::protobuf::Message& config,
                              const std::function<void()>& validate) {
  try {
    if (!app.config_path().empty()) config::LoadTextFile(app.config_path(), config);
    if (validate) validate();
  } catch (const std::exception& error) {
    spdlog::error("{}", config::InFile(app.config_path(), error.what()));
    return kExitBadConfig;
  }
  return std::nullopt;
}

int RunWithNode(App& app, const std::function<int(transport::Node&)>& serve) {
  try {
    transport::Node node(app.NodeOptions());
    return serve(node);
  } catch (const std::exception& error) {
    spdlog::error("{}", error.what());
    return kExitFailure;
  }
}

}  // namespace tentacle::app
