// The identities a launch manifest needs: one per service that joins the domain, named as its
// process will look itself up (--identity, else --name, else the executable's own name), with
// the shipped grant of its executable (folder.h). A service whose executable the table does not
// know (a lab's own) is an error that says how to grant it.
#pragma once

#include <string>
#include <vector>

#include "tentacle/config/launch.pb.h"
#include "tentacle/security/folder.h"

namespace tentacle::security {

/// The grants of `manifest`'s services (named `manifest_name` in errors); SecurityError for a
/// service it cannot grant. Services that run the same identity give one grant.
std::vector<Grant> GrantsOfManifest(const config::LaunchManifest& manifest,
                                    const std::string& manifest_name);

}  // namespace tentacle::security
