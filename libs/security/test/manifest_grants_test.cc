// GrantsOfManifest: the shipped manifests' services get the shipped grants under the names their
// processes use; simulators get none; a lab's own executable is an error saying how to grant it.
#include "tentacle/security/manifest_grants.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "tentacle/config/text_config.h"

namespace tentacle::security {
namespace {

std::vector<std::string> Names(const std::vector<Grant>& grants) {
  std::vector<std::string> names;
  for (const auto& g : grants) names.push_back(g.name);
  std::sort(names.begin(), names.end());
  return names;
}

TEST(GrantsOfManifest, TheShippedManifests) {
  config::LaunchManifest sim;
  config::LoadTextFile(std::string(TENTACLE_SOURCE_DIR) + "/deploy/sim-rig/manifest.txtpb", sim);
  EXPECT_EQ(Names(GrantsOfManifest(sim, "sim-rig")),
            (std::vector<std::string>{"actuation", "control", "detection", "haptics", "monitor",
                                      "record", "sensing", "session", "web"}));
  config::LaunchManifest three;
  config::LoadTextFile(std::string(TENTACLE_SOURCE_DIR) + "/deploy/three-host/sim-manifest.txtpb",
                       three);
  const auto names = Names(GrantsOfManifest(three, "three-host"));
  EXPECT_TRUE(std::find(names.begin(), names.end(), "actuation") != names.end());
  EXPECT_TRUE(std::find(names.begin(), names.end(), "sim-dxl") == names.end());
}

TEST(GrantsOfManifest, NamesFromTheArgumentsAndUnknownExecutablesRefused) {
  config::LaunchManifest m;
  auto* a = m.add_services();
  a->set_name("left");
  a->set_command("tentacle-actuation");
  a->add_args("--name");
  a->add_args("actuation-left");
  auto* b = m.add_services();
  b->set_name("rec");
  b->set_command("/usr/bin/tentacle-record");
  b->add_args("--identity");
  b->add_args("recorder");
  const auto grants = GrantsOfManifest(m, "m");
  ASSERT_EQ(grants.size(), 2u);
  EXPECT_EQ(grants[0].name, "actuation-left");
  EXPECT_EQ(grants[1].name, "recorder");
  auto* c = m.add_services();
  c->set_name("mine");
  c->set_command("my-force-sensor");
  try {
    GrantsOfManifest(m, "m");
    ADD_FAILURE() << "no error";
  } catch (const SecurityError& e) {
    EXPECT_NE(std::string(e.what()).find("tentaclectl security add my-force-sensor"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace tentacle::security
