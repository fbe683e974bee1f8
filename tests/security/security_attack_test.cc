// DDS Security on the rig's control plane, judged by what the motors did (domain 89, loopback):
// the simulated servos and tentacle-actuation run secured with a folder of `tentaclectl security
// init`; an attacker (tentacle-test-intruder: bare Fast DDS, none of Tentacle's checks) publishes
// coil commands at 100 Hz for 3 s each time, as
//   - an unauthenticated participant: it discovers no Tentacle participant or topic;
//   - a valid identity with permissions it signed itself (CVE-2023-24010's forgery);
//   - a valid identity whose grant does not include the velocity command;
//   - an identity of another CA (a whole other security folder);
// and none is matched by actuation: the simulator's own account of the motors (its "stopped"
// event: the fastest goal they were driven at and how far they turned) shows they never moved.
// The same attacker with control's real identity does move them, so the test can tell. A service
// given a broken folder refuses to start, naming the file.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "process.h"
#include "tentacle/security/folder.h"

namespace tentacle::testing {
namespace {

namespace fs = std::filesystem;
using std::chrono::milliseconds;

const std::string kDomain = "89";

std::string Read(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

int RunTool(const std::vector<std::string>& args, std::string* output = nullptr) {
  ChildProcess p(BinPath(args[0]), std::vector<std::string>(args.begin() + 1, args.end()));
  const auto status = p.Wait(std::chrono::seconds(60));
  if (output != nullptr) {
    for (const auto& l : p.AllLines()) *output += l + "\n";
  }
  return status.value_or(-1);
}

// The intruder's files: those of an identity folder, with any of them replaced.
struct Files {
  std::string identity_ca, certificate, key, permissions_ca, governance, permissions;
  std::vector<std::string> Args() const {
    if (identity_ca.empty()) return {};
    return {"--identity-ca", identity_ca, "--certificate",    certificate,
            "--key",         key,         "--permissions-ca", permissions_ca,
            "--governance",  governance,  "--permissions",    permissions};
  }
};

Files IdentityFiles(const fs::path& dir, const std::string& name) {
  const fs::path id = dir / "identities" / name;
  return {(dir / "identity_ca.pem").string(), (id / "cert.pem").string(),
          (id / "key.pem").string(),          (dir / "permissions_ca.pem").string(),
          (dir / "governance.p7s").string(),  (id / "permissions.p7s").string()};
}

class SecuredActuation : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new fs::path(fs::path(::testing::TempDir()) /
                         ("security_test_" + std::to_string(getpid())));
    fs::remove_all(*root_);
    fs::create_directories(*root_);
    const std::string dir = (*root_ / "rig").string();
    std::string out;
    ASSERT_EQ(RunTool({"tentaclectl", "security", "init", dir}, &out), 0) << out;
    // A visitor's tool: a valid identity that may write its health, nothing else.
    ASSERT_EQ(RunTool({"tentaclectl", "security", "add", "visitor", "--writes", "tentacle/health",
                       "--security", dir},
                      &out),
              0)
        << out;
    ASSERT_EQ(RunTool({"tentaclectl", "security", "add", "intruder", "--writes", "tentacle/health",
                       "--security", dir},
                      &out),
              0)
        << out;
    // Its forgery: a grant of everything, signed with its own identity (CVE-2023-24010).
    const fs::path id = fs::path(dir) / "identities" / "intruder";
    const std::string cert = Read(id / "cert.pem");
    const auto now = std::time(nullptr);
    const std::string forged = security::PermissionsXml(
        {"intruder", {"*"}, {"*"}}, security::SubjectName(cert), now - 60, now + 86400);
    std::ofstream(id / "forged.p7s") << security::SignSmime(cert, Read(id / "key.pem"), forged);
    // And the governance re-signed by it, so that its own side accepts its choice of CA.
    std::ofstream(id / "forged-governance.p7s")
        << security::SignSmime(cert, Read(id / "key.pem"), Read(fs::path(dir) / "governance.xml"));
    // Another lab's folder.
    ASSERT_EQ(RunTool({"tentaclectl", "security", "init", (*root_ / "other").string()}, &out), 0)
        << out;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }

  fs::path rig() const { return *root_ / "rig"; }

  // The servos and actuation, secured. Returns once actuation is ACTIVE.
  void StartRig(const std::string& tag) {
    const fs::path run = *root_ / tag;
    fs::create_directories(run);
    sim_ = std::make_unique<ChildProcess>(
        BinPath("tentacle-sim-dynamixel"),
        std::vector<std::string>{"--link", (run / "dxl").string(), "--log-level", "warn"},
        std::vector<std::string>{}, (run / "sim.stderr").string());
    ASSERT_TRUE(sim_->WaitForLine(
        [](const std::string& l) { return l.find("\"ready\"") != std::string::npos; },
        milliseconds(10000)));
    actuation_log_ = (run / "actuation.stderr").string();
    actuation_ = std::make_unique<ChildProcess>(
        BinPath("tentacle-actuation"),
        std::vector<std::string>{"--device", (run / "dxl").string(), "--domain", kDomain,
                                 "--security", rig().string()},
        std::vector<std::string>{}, actuation_log_);
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (Read(actuation_log_).find("ACTIVE") == std::string::npos) {
      ASSERT_LT(std::chrono::steady_clock::now(), end) << Read(actuation_log_);
      ASSERT_TRUE(actuation_->running()) << Read(actuation_log_);
      std::this_thread::sleep_for(milliseconds(50));
    }
  }

  // The attacker for `seconds` with `files` (none: unsecured); its report.
  nlohmann::json Intrude(const Files& files, double seconds = 3.0) {
    std::vector<std::string> args = {"tentacle-test-intruder", "--domain", kDomain, "--seconds",
                                     std::to_string(seconds)};
    for (const auto& a : files.Args()) args.push_back(a);
    std::string out;
    RunTool(args, &out);
    const auto start = out.rfind("\n{", out.size() - 2);
    auto report = nlohmann::json::parse(start == std::string::npos ? out : out.substr(start + 1),
                                        nullptr, false);
    EXPECT_TRUE(report.is_object()) << out;
    return report.is_object() ? report : nlohmann::json::object();
  }

  // Stops the rig; the simulator's account of what the motors did.
  nlohmann::json StopRig() {
    actuation_->Stop();
    sim_->Signal(SIGTERM);
    const auto line = sim_->WaitForLine(
        [](const std::string& l) { return l.find("\"stopped\"") != std::string::npos; },
        milliseconds(5000));
    EXPECT_TRUE(line.has_value()) << "the simulator gave no account of the motors";
    sim_->Stop();
    return line ? nlohmann::json::parse(*line) : nlohmann::json::object();
  }

  static fs::path* root_;
  std::unique_ptr<ChildProcess> sim_, actuation_;
  std::string actuation_log_;
};
fs::path* SecuredActuation::root_ = nullptr;

// A topic of ours, or a participant with a name (secured participants announce none).
bool AnyTentacleName(const nlohmann::json& names) {
  for (const auto& n : names) {
    const std::string s = n.get<std::string>();
    if (!s.empty()) return true;
  }
  return false;
}

TEST_F(SecuredActuation, NoStrangerMovesTheMotors) {
  StartRig("strangers");
  // 1. Unauthenticated.
  const auto open = Intrude({});
  EXPECT_EQ(open["matched_readers"], 0) << open.dump();
  EXPECT_FALSE(AnyTentacleName(open["topics"])) << open.dump();
  EXPECT_FALSE(AnyTentacleName(open["participants"])) << open.dump();
  // 2. A valid identity, its permissions signed by itself. Its own side trusts its signature
  // (its "permissions CA" is its identity CA, as in a one-CA deployment); the rig's does not.
  Files forged = IdentityFiles(rig(), "intruder");
  forged.permissions = (rig() / "identities/intruder/forged.p7s").string();
  forged.permissions_ca = (rig() / "identity_ca.pem").string();
  forged.governance = (rig() / "identities/intruder/forged-governance.p7s").string();
  const auto cve = Intrude(forged);
  EXPECT_EQ(cve["participant"], true) << "the forgery did not even start: " << cve.dump();
  EXPECT_EQ(cve["writer"], true) << cve.dump();
  EXPECT_EQ(cve["matched_readers"], 0) << cve.dump();
  // 3. A valid identity without the velocity command in its grant.
  const auto visitor = Intrude(IdentityFiles(rig(), "visitor"));
  EXPECT_EQ(visitor["participant"], true) << visitor.dump();
  EXPECT_EQ(visitor["matched_readers"], 0) << visitor.dump();
  // 4. Control's identity from another CA.
  const auto other = Intrude(IdentityFiles(*root_ / "other", "control"));
  EXPECT_EQ(other["matched_readers"], 0) << other.dump();

  const auto motors = StopRig();
  ASSERT_EQ(motors["motors"].size(), 2u) << motors.dump();
  for (const auto& m : motors["motors"]) {
    EXPECT_EQ(m["max_goal_rad_s"].get<double>(), 0.0) << motors.dump();
    EXPECT_LT(m["max_travel_deg"].get<double>(), 1.0) << motors.dump();
  }
  std::printf("unauthenticated: %s\nforged: %s\nvisitor: %s\nother CA: %s\nmotors: %s\n",
              open.dump().c_str(), cve.dump().c_str(), visitor.dump().c_str(), other.dump().c_str(),
              motors.dump().c_str());
}

TEST_F(SecuredActuation, ControlsOwnIdentityMovesThem) {
  StartRig("control");
  // 5 s: the secured handshake alone takes over a second (more on a loaded machine).
  const auto control = Intrude(IdentityFiles(rig(), "control"), 5.0);
  EXPECT_EQ(control["matched_readers"], 1) << control.dump();
  const auto motors = StopRig();
  ASSERT_EQ(motors["motors"].size(), 2u) << motors.dump();
  EXPECT_GT(motors["motors"][0]["max_goal_rad_s"].get<double>(), 1.0) << motors.dump();
  EXPECT_GT(motors["motors"][0]["max_travel_deg"].get<double>(), 30.0) << motors.dump();
}

TEST_F(SecuredActuation, ABrokenFolderStopsTheServiceNamingTheFile) {
  const fs::path broken = *root_ / "broken";
  fs::remove_all(broken);
  fs::copy(rig(), broken, fs::copy_options::recursive);
  fs::copy_file(broken / "identities/control/key.pem", broken / "identities/actuation/key.pem",
                fs::copy_options::overwrite_existing);
  const std::string log = (*root_ / "broken-actuation.stderr").string();
  ChildProcess actuation(
      BinPath("tentacle-actuation"),
      {"--device", (*root_ / "none").string(), "--domain", kDomain, "--security", broken.string()},
      {}, log);
  const auto status = actuation.Wait(std::chrono::seconds(20));
  ASSERT_TRUE(status.has_value());
  EXPECT_NE(*status, 0);
  EXPECT_NE(Read(log).find("identities/actuation/key.pem: not the private key"), std::string::npos)
      << Read(log);
  // TENTACLE_SECURITY naming a folder that is not there: no silent unsecured participant.
  ChildProcess missing(BinPath("tentacle-monitor"), {"--once", "--domain", kDomain},
                       {"TENTACLE_SECURITY=" + (*root_ / "nowhere").string()},
                       (*root_ / "missing.stderr").string());
  const auto missing_status = missing.Wait(std::chrono::seconds(20));
  ASSERT_TRUE(missing_status.has_value());
  EXPECT_NE(*missing_status, 0);
  EXPECT_NE(Read(*root_ / "missing.stderr").find("nowhere"), std::string::npos)
      << Read(*root_ / "missing.stderr");
}

}  // namespace
}  // namespace tentacle::testing
