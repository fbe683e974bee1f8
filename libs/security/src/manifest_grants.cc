#include "tentacle/security/manifest_grants.h"

#include <algorithm>
#include <filesystem>

namespace tentacle::security {

std::vector<Grant> GrantsOfManifest(const config::LaunchManifest& manifest,
                                    const std::string& manifest_name) {
  std::vector<Grant> grants;
  for (const auto& service : manifest.services()) {
    if (JoinsNoDomain(service.command())) continue;
    std::string base = std::filesystem::path(service.command()).filename().string();
    std::string name = base.rfind("tentacle-", 0) == 0 ? base.substr(9) : base;
    std::string identity;
    const auto& args = service.args();
    for (int i = 0; i + 1 < args.size(); ++i) {
      if (args[i] == "--name") name = args[i + 1];
      if (args[i] == "--identity") identity = args[i + 1];
    }
    if (!identity.empty()) name = identity;
    Grant grant;
    if (!GrantForExecutable(service.command(), name, &grant)) {
      throw SecurityError(manifest_name + ": service '" + service.name() + "' runs '" +
                          service.command() +
                          "', whose topics tentaclectl does not know: grant it with `tentaclectl "
                          "security add " +
                          name + " --writes TOPIC,... --reads TOPIC,...`");
    }
    if (std::none_of(grants.begin(), grants.end(),
                     [&](const Grant& g) { return g.name == grant.name; })) {
      grants.push_back(std::move(grant));
    }
  }
  return grants;
}

}  // namespace tentacle::security
