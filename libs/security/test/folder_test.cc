// folder.h: `security init` makes a folder whose every identity passes the checks the plugins
// make, with secret files 0600; and each way a folder can be wrong (missing, expired,
// mismatched, forged, one CA for both) is refused naming the file.
#include "tentacle/security/folder.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "tentacle/msg/topic_catalog.h"

namespace tentacle::security {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void Write(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

unsigned Mode(const fs::path& path) {
  struct stat st {};
  EXPECT_EQ(::stat(path.c_str(), &st), 0) << path;
  return st.st_mode & 0777;
}

// One folder for the whole suite: making keys is quick, but not free.
class SecurityFolder : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(::testing::TempDir() + "/security_folder_" + std::to_string(getpid()));
    fs::remove_all(*dir_);
    InitFolder(*dir_, ShippedGrants(), 365);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  // A copy of the folder to break.
  std::string Copy(const std::string& tag) {
    const std::string copy = *dir_ + "-" + tag;
    fs::remove_all(copy);
    fs::copy(*dir_, copy, fs::copy_options::recursive);
    return copy;
  }
  // The message of the refusal of identity `name` in `dir`, "" if accepted.
  static std::string Refusal(const std::string& dir, const std::string& name,
                             std::time_t now = std::time(nullptr)) {
    try {
      ParticipantProperties(dir, name, now);
      return "";
    } catch (const SecurityError& e) {
      return e.what();
    }
  }
  static std::string* dir_;
};
std::string* SecurityFolder::dir_ = nullptr;

TEST_F(SecurityFolder, EveryShippedIdentityIsUsableAndSecretsAreOwnerOnly) {
  const fs::path root(*dir_);
  const auto names = IdentitiesOf(*dir_);
  ASSERT_EQ(names.size(), ShippedGrants().size());
  for (const auto& grant : ShippedGrants()) {
    EXPECT_TRUE(std::find(names.begin(), names.end(), grant.name) != names.end()) << grant.name;
    EXPECT_EQ(Refusal(*dir_, grant.name), "") << grant.name;
    EXPECT_EQ(Mode(root / "identities" / grant.name / "key.pem"), 0600u) << grant.name;
  }
  EXPECT_EQ(Mode(root / "private"), 0700u);
  EXPECT_EQ(Mode(root / "private" / "identity_ca.key"), 0600u);
  EXPECT_EQ(Mode(root / "private" / "permissions_ca.key"), 0600u);
  const auto props = ParticipantProperties(*dir_, "actuation", std::time(nullptr));
  ASSERT_EQ(props.size(), 9u);
  for (const auto& [name, value] : props) {
    if (value.rfind("file://", 0) == 0) EXPECT_TRUE(fs::exists(value.substr(7))) << name;
  }
  EXPECT_FALSE(SamePublicKey(Read(root / "identity_ca.pem"), Read(root / "permissions_ca.pem")));
  EXPECT_THROW(InitFolder(*dir_, ShippedGrants(), 365), SecurityError);  // never overwritten
}

TEST_F(SecurityFolder, RefusesWhatIsMissingExpiredOrMismatchedNamingTheFile) {
  EXPECT_NE(Refusal(*dir_, "nobody").find("no identity 'nobody'"), std::string::npos);
  EXPECT_NE(Refusal(*dir_, "../x").find("identity name"), std::string::npos);
  const auto now = std::time(nullptr);
  const std::string expired = Refusal(*dir_, "sensing", now + 400 * 86400);
  EXPECT_NE(expired.find("identities/sensing/cert.pem"), std::string::npos) << expired;
  EXPECT_NE(expired.find("expired"), std::string::npos) << expired;

  const std::string missing = Copy("missing");
  fs::remove(fs::path(missing) / "identities/control/cert.pem");
  EXPECT_NE(Refusal(missing, "control").find("identities/control/cert.pem: cannot be read"),
            std::string::npos);

  const std::string swapped = Copy("swapped");
  fs::copy_file(fs::path(swapped) / "identities/control/key.pem",
                fs::path(swapped) / "identities/sensing/key.pem",
                fs::copy_options::overwrite_existing);
  EXPECT_NE(Refusal(swapped, "sensing").find("identities/sensing/key.pem: not the private key"),
            std::string::npos);

  const std::string borrowed = Copy("borrowed");  // control's grant under sensing's name
  fs::copy_file(fs::path(borrowed) / "identities/control/permissions.p7s",
                fs::path(borrowed) / "identities/sensing/permissions.p7s",
                fs::copy_options::overwrite_existing);
  const std::string b = Refusal(borrowed, "sensing");
  EXPECT_NE(b.find("permissions.p7s: grants 'CN=control,O=Tentacle'"), std::string::npos) << b;
}

TEST_F(SecurityFolder, RefusesPermissionsAProcessSignedItselfAndOneCaForBoth) {
  // CVE-2023-24010's forgery: a valid identity signs a grant of its own.
  const std::string forged = Copy("forged");
  const fs::path id = fs::path(forged) / "identities/monitor";
  Grant everything{"monitor", {"*"}, {"*"}};
  const std::string cert = Read(id / "cert.pem");
  const std::string xml = PermissionsXml(everything, SubjectName(cert), std::time(nullptr) - 60,
                                         std::time(nullptr) + 86400);
  Write(id / "permissions.p7s", SignSmime(cert, Read(id / "key.pem"), xml));
  const std::string f = Refusal(forged, "monitor");
  EXPECT_NE(f.find("identities/monitor/permissions.p7s"), std::string::npos) << f;

  const std::string one_ca = Copy("one-ca");
  fs::copy_file(fs::path(one_ca) / "identity_ca.pem", fs::path(one_ca) / "permissions_ca.pem",
                fs::copy_options::overwrite_existing);
  EXPECT_NE(Refusal(one_ca, "monitor").find("CVE-2023-24010"), std::string::npos);

  // An identity from another folder's CA.
  const std::string other = *dir_ + "-other";
  fs::remove_all(other);
  InitFolder(other, {{"control", {}, {}}}, 30);
  const std::string stranger = Copy("stranger");
  fs::remove_all(fs::path(stranger) / "identities/control");
  fs::copy(fs::path(other) / "identities/control", fs::path(stranger) / "identities/control");
  const std::string s = Refusal(stranger, "control");
  EXPECT_NE(s.find("identities/control/cert.pem: not a valid identity"), std::string::npos) << s;
}

TEST_F(SecurityFolder, AddGrantsOneMoreProcessAndRotatesAnIdentity) {
  const std::string copy = Copy("add");
  AddIdentity(copy, {"my-recorder", {"tentacle/health"}, {"tentacle/emg/raw"}}, 30);
  EXPECT_EQ(Refusal(copy, "my-recorder"), "");
  const std::string xml = Read(fs::path(copy) / "identities/my-recorder/permissions.xml");
  EXPECT_NE(xml.find("<topic>tentacle/emg/raw</topic>"), std::string::npos);
  EXPECT_NE(xml.find("<default>DENY</default>"), std::string::npos);
  const std::string before = Read(fs::path(copy) / "identities/sensing/cert.pem");
  AddIdentity(copy, ShippedGrants()[0], 30);  // sensing again: a new key and certificate
  EXPECT_NE(Read(fs::path(copy) / "identities/sensing/cert.pem"), before);
  EXPECT_EQ(Refusal(copy, "sensing"), "");
  const std::string no_keys = Copy("no-keys");
  fs::remove_all(fs::path(no_keys) / "private");
  EXPECT_THROW(AddIdentity(no_keys, {"x", {}, {}}, 30), SecurityError);
}

TEST(ShippedGrants, FollowTheTopicTable) {
  const auto known = [](const std::string& topic) {
    if (topic == "_fastdds_statistics_*" || topic == "tentacle/bench/*") return true;
    return std::any_of(msg::kTopicCatalog.begin(), msg::kTopicCatalog.end(),
                       [&](const auto& e) { return e.topic == topic; });
  };
  std::map<std::string, std::vector<std::string>> writers;
  for (const auto& g : ShippedGrants()) {
    for (const auto& t : g.publish) {
      EXPECT_TRUE(known(t)) << g.name << " writes " << t;
      writers[t].push_back(g.name);
    }
    for (const auto& t : g.subscribe) EXPECT_TRUE(known(t)) << g.name << " reads " << t;
  }
  EXPECT_EQ(writers["tentacle/control/velocity_command"], std::vector<std::string>{"control"});
  EXPECT_EQ(writers["tentacle/actuation/motor_state"], std::vector<std::string>{"actuation"});
  EXPECT_EQ(writers["tentacle/emg/envelope"], std::vector<std::string>{"sensing"});
  Grant g;
  ASSERT_TRUE(GrantForExecutable("/opt/tentacle/bin/tentacle-actuation", "actuation-left", &g));
  EXPECT_EQ(g.name, "actuation-left");
  EXPECT_FALSE(GrantForExecutable("my-own-service", "x", &g));
  EXPECT_TRUE(JoinsNoDomain("tentacle-sim-band"));
}

}  // namespace
}  // namespace tentacle::security
