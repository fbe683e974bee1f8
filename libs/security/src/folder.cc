#include "tentacle/security/folder.h"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "tentacle/msg/topic_catalog.h"
#include "tentacle/textio/lines.h"

namespace tentacle::security {
namespace fs = std::filesystem;
namespace {

constexpr const char* kHealth = "tentacle/health";
constexpr const char* kEmgRaw = "tentacle/emg/raw";
constexpr const char* kEnvelope = "tentacle/emg/envelope";
constexpr const char* kActivation = "tentacle/control/activation";
constexpr const char* kVelocity = "tentacle/control/velocity_command";
constexpr const char* kMotorState = "tentacle/actuation/motor_state";
constexpr const char* kContact = "tentacle/detection/contact";
constexpr const char* kKinematics = "tentacle/kinematics/state";
constexpr const char* kTactorCommand = "tentacle/haptics/tactor_command";
constexpr const char* kTactorState = "tentacle/haptics/tactor_state";
constexpr const char* kCalibrationRequest = "tentacle/control/calibration_request";
constexpr const char* kCalibrationState = "tentacle/control/calibration_state";
// Fast DDS's statistics topics, written when a process enables them (FASTDDS_STATISTICS).
constexpr const char* kStatistics = "_fastdds_statistics_*";
constexpr const char* kBench = "tentacle/bench/*";

std::vector<std::string> EveryTopic() {
  std::vector<std::string> topics;
  for (const auto& entry : msg::kTopicCatalog) topics.emplace_back(entry.topic);
  return topics;
}

struct Shipped {
  const char* executable;
  Grant grant;
};

const std::vector<Shipped>& ShippedTable() {
  static const std::vector<Shipped> table = [] {
    std::vector<Shipped> t = {
        {"tentacle-sensing", {"sensing", {kEmgRaw, kEnvelope}, {}}},
        {"tentacle-control",
         {"control",
          {kActivation, kVelocity, kCalibrationState},
          {kEnvelope, kMotorState, kContact, kCalibrationRequest}}},
        {"tentacle-actuation", {"actuation", {kMotorState}, {kVelocity}}},
        {"tentacle-detection", {"detection", {kContact}, {kMotorState}}},
        {"tentacle-haptics",
         {"haptics", {kTactorCommand, kTactorState, kKinematics}, {kMotorState, kContact}}},
        {"tentacle-monitor", {"monitor", {}, {kHealth}}},
        {"tentacle-session",
         {"session",
          {kCalibrationRequest},
          {kActivation, kCalibrationState, kContact, kHealth, kMotorState, kTactorState,
           kKinematics}}},
        {"tentacle-record", {"record", {}, EveryTopic()}},
        {"tentacle-web", {"web", {}, EveryTopic()}},
        // calibrate, load; study zones reads the coiling servo's rotation (the hidden reference).
        {"tentaclectl", {"tentaclectl", {kCalibrationRequest}, {kCalibrationState, kMotorState}}},
        // The transport benchmark's own topics (tentacle-bench-transport --security).
        {"tentacle-bench-transport", {"bench-transport", {kBench}, {kBench}}},
    };
    for (auto& s : t) {
      // Every process reports its health (the monitor does not, but may) and may publish
      // Fast DDS's statistics when they are turned on.
      s.grant.publish.emplace_back(kHealth);
      s.grant.publish.emplace_back(kStatistics);
    }
    return t;
  }();
  return table;
}

std::string Basename(const std::string& command) { return fs::path(command).filename().string(); }

std::string Escape(const std::string& text) { return textio::XmlEscape(text); }

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw SecurityError(path.string() + ": cannot be read (" + std::strerror(errno) + ")");
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void WriteFile(const fs::path& path, const std::string& text, fs::perms perms) {
  const fs::path temp = path.string() + ".tmp";
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw SecurityError(temp.string() + ": cannot be written (" + std::strerror(errno) + ")");
    // The permissions before the secret goes in.
    fs::permissions(temp, perms);
    out << text;
    out.flush();
    if (!out) throw SecurityError(temp.string() + ": write failed");
  }
  fs::rename(temp, path);
}

void MakeFolder(const fs::path& path, fs::perms perms) {
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec) throw SecurityError(path.string() + ": cannot be created (" + ec.message() + ")");
  fs::permissions(path, perms);
}

constexpr fs::perms kPublic =
    fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read | fs::perms::others_read;
constexpr fs::perms kSecret = fs::perms::owner_read | fs::perms::owner_write;
constexpr fs::perms kPrivateFolder = fs::perms::owner_all;
constexpr fs::perms kFolder = fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                              fs::perms::others_read | fs::perms::others_exec;

struct Paths {
  explicit Paths(const std::string& dir) : root(fs::absolute(dir).lexically_normal()) {}
  fs::path root;
  fs::path identity_ca() const { return root / "identity_ca.pem"; }
  fs::path permissions_ca() const { return root / "permissions_ca.pem"; }
  fs::path identity_ca_key() const { return root / "private" / "identity_ca.key"; }
  fs::path permissions_ca_key() const { return root / "private" / "permissions_ca.key"; }
  fs::path governance_xml() const { return root / "governance.xml"; }
  fs::path governance() const { return root / "governance.p7s"; }
  fs::path identity(const std::string& name) const { return root / "identities" / name; }
};

void CheckName(const std::string& name) {
  const bool ok = !name.empty() && name.size() <= 63 &&
                  std::all_of(name.begin(), name.end(),
                              [](char c) {
                                return std::isalnum(static_cast<unsigned char>(c)) || c == '-' ||
                                       c == '_' || c == '.';
                              }) &&
                  name[0] != '.';
  if (!ok) {
    throw SecurityError("identity name '" + name +
                        "': 1..63 letters, digits, '-', '_' or '.', not starting with '.'");
  }
}

void WriteIdentity(const Paths& p, const Grant& grant, int days) {
  CheckName(grant.name);
  const std::string ca = ReadFile(p.identity_ca());
  const std::string ca_key = ReadFile(p.identity_ca_key());
  const std::string permissions_ca = ReadFile(p.permissions_ca());
  const std::string permissions_key = ReadFile(p.permissions_ca_key());
  const fs::path dir = p.identity(grant.name);
  MakeFolder(dir, kPrivateFolder);
  const std::string key = GenerateKeyPem();
  const std::string cert = IssueCertificatePem(ca, ca_key, key, grant.name, days);
  const Validity validity = ValidityOf(cert);
  const std::string permissions =
      PermissionsXml(grant, SubjectName(cert), validity.not_before, validity.not_after);
  WriteFile(dir / "key.pem", key, kSecret);
  WriteFile(dir / "cert.pem", cert, kPublic);
  WriteFile(dir / "permissions.xml", permissions, kPublic);
  WriteFile(dir / "permissions.p7s", SignSmime(permissions_ca, permissions_key, permissions),
            kPublic);
}

// The text between <tag> and </tag>, or "".
std::string Element(const std::string& xml, const std::string& tag) {
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  const auto begin = xml.find(open);
  if (begin == std::string::npos) return "";
  const auto end = xml.find(close, begin);
  if (end == std::string::npos) return "";
  return xml.substr(begin + open.size(), end - begin - open.size());
}

std::string Unescape(std::string text) {
  const std::pair<const char*, const char*> entities[] = {
      {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&amp;", "&"}};
  for (const auto& [from, to] : entities) {
    for (std::size_t at = 0; (at = text.find(from, at)) != std::string::npos; at += 1) {
      text.replace(at, std::strlen(from), to);
    }
  }
  return text;
}

std::time_t ParseIsoUtc(const std::string& text) {
  std::tm tm{};
  std::istringstream in(text);
  in >> std::get_time(&tm, "%Y-%m-%dT%H:%M:%S");
  if (in.fail()) return -1;
  return timegm(&tm);
}

}  // namespace

std::string IsoUtc(std::time_t t) {
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%S", &tm);
  return text;
}

const std::vector<Grant>& ShippedGrants() {
  static const std::vector<Grant> grants = [] {
    std::vector<Grant> g;
    for (const auto& s : ShippedTable()) g.push_back(s.grant);
    return g;
  }();
  return grants;
}

bool GrantForExecutable(const std::string& command, const std::string& name, Grant* grant) {
  const std::string base = Basename(command);
  for (const auto& s : ShippedTable()) {
    if (base == s.executable) {
      *grant = s.grant;
      grant->name = name;
      return true;
    }
  }
  return false;
}

bool JoinsNoDomain(const std::string& command) {
  const std::string base = Basename(command);
  return base == "tentacle-sim-emg" || base == "tentacle-sim-dynamixel" ||
         base == "tentacle-sim-band";
}

std::string GovernanceXml() {
  const char* rule = R"(        <topic_rule>
          <topic_expression>%s</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
)";
  const auto topic_rule = [&](const std::string& expression) {
    std::string r = rule;
    r.replace(r.find("%s"), 2, expression);
    return r;
  };
  return std::string(R"(<?xml version="1.0" encoding="UTF-8"?>
<!-- Tentacle's governance (tentaclectl security init; docs/security.md): no unauthenticated
     participant, every topic access-controlled, discovery, liveliness and every sample's
     submessage and payload encrypted. The whole-message (RTPS) protection is off: it encrypts
     each message again for every participant it goes to, which on the 2-core rig computer
     cost 454 deadline misses in a grasp; the submessage and payload protection leave nothing of
     a sample readable or forgeable without it. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>232</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>NONE</rtps_protection_kind>
      <topic_access_rules>
)") + topic_rule(kStatistics) +
         topic_rule("*") + R"(      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";
}

std::string PermissionsXml(const Grant& grant, const std::string& subject, std::time_t not_before,
                           std::time_t not_after) {
  std::ostringstream x;
  const auto topics = [&](const char* kind, const std::vector<std::string>& list) {
    if (list.empty()) return;
    x << "        <" << kind << ">\n          <topics>\n";
    for (const auto& t : list) x << "            <topic>" << Escape(t) << "</topic>\n";
    x << "          </topics>\n        </" << kind << ">\n";
  };
  x << R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name=")"
    << Escape(grant.name) << R"(">
      <subject_name>)"
    << Escape(subject) << R"(</subject_name>
      <validity>
        <not_before>)"
    << IsoUtc(not_before) << R"(</not_before>
        <not_after>)"
    << IsoUtc(not_after) << R"(</not_after>
      </validity>
      <allow_rule>
        <domains><id_range><min>0</min><max>232</max></id_range></domains>
)";
  topics("publish", grant.publish);
  topics("subscribe", grant.subscribe);
  x << R"(      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
)";
  return x.str();
}

void InitFolder(const std::string& dir, const std::vector<Grant>& grants, int days) {
  const Paths p(dir);
  std::error_code ec;
  if (fs::exists(p.identity_ca(), ec) || fs::exists(p.identity_ca_key(), ec)) {
    throw SecurityError(p.root.string() +
                        " already holds a security folder (its identities may be deployed): "
                        "add identities with `tentaclectl security add`, or remove the folder");
  }
  MakeFolder(p.root, kFolder);
  MakeFolder(p.root / "private", kPrivateFolder);
  MakeFolder(p.root / "identities", kFolder);
  // Two authorities, two keys: the permissions CA never signs an identity (CVE-2023-24010).
  const std::string identity_key = GenerateKeyPem();
  const std::string permissions_key = GenerateKeyPem();
  WriteFile(p.identity_ca_key(), identity_key, kSecret);
  WriteFile(p.permissions_ca_key(), permissions_key, kSecret);
  WriteFile(p.identity_ca(), MakeCaCertificatePem(identity_key, "Tentacle identity CA", days),
            kPublic);
  const std::string permissions_ca =
      MakeCaCertificatePem(permissions_key, "Tentacle permissions CA", days);
  WriteFile(p.permissions_ca(), permissions_ca, kPublic);
  const std::string governance = GovernanceXml();
  WriteFile(p.governance_xml(), governance, kPublic);
  WriteFile(p.governance(), SignSmime(permissions_ca, permissions_key, governance), kPublic);
  for (const Grant& g : grants) WriteIdentity(p, g, days);
}

void AddIdentity(const std::string& dir, const Grant& grant, int days) {
  const Paths p(dir);
  std::error_code ec;
  if (!fs::exists(p.identity_ca_key(), ec) || !fs::exists(p.permissions_ca_key(), ec)) {
    throw SecurityError(p.root.string() +
                        " holds no CA keys (private/): add identities where the folder was "
                        "made with `tentaclectl security init`");
  }
  WriteIdentity(p, grant, days);
}

std::vector<std::string> IdentitiesOf(const std::string& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(Paths(dir).root / "identities", ec)) {
    if (entry.is_directory()) names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<std::pair<std::string, std::string>> ParticipantProperties(const std::string& dir,
                                                                       const std::string& name,
                                                                       std::time_t now) {
  const Paths p(dir);
  CheckName(name);
  const fs::path id = p.identity(name);
  std::error_code ec;
  if (!fs::is_directory(id, ec)) {
    throw SecurityError(id.string() + ": no identity '" + name + "' in the security folder " +
                        p.root.string() + " (tentaclectl security add " + name + " ...)");
  }
  const fs::path cert_path = id / "cert.pem", key_path = id / "key.pem",
                 permissions_path = id / "permissions.p7s";
  const std::string identity_ca = ReadFile(p.identity_ca());
  const std::string permissions_ca = ReadFile(p.permissions_ca());
  const std::string cert = ReadFile(cert_path);
  const std::string key = ReadFile(key_path);
  const std::string governance = ReadFile(p.governance());
  const std::string permissions = ReadFile(permissions_path);
  const auto in = [](const fs::path& path, const std::string& what) {
    return SecurityError(path.string() + ": " + what);
  };
  bool same_authority = false;
  try {
    same_authority = SamePublicKey(identity_ca, permissions_ca);
  } catch (const SecurityError& e) {
    throw in(p.permissions_ca(), e.what());
  }
  if (same_authority) {
    throw in(p.permissions_ca(),
             "the permissions CA has the identity CA's key: a participant could sign its own "
             "permissions (CVE-2023-24010); make the folder with tentaclectl security init");
  }
  std::string problem;
  try {
    problem = CheckIssuedBy(identity_ca, cert, now);
  } catch (const SecurityError& e) {
    throw in(cert_path, e.what());
  }
  if (!problem.empty()) {
    throw in(cert_path, "not a valid identity of " + p.identity_ca().string() + ": " + problem);
  }
  bool key_ok = false;
  try {
    key_ok = KeyMatchesCertificate(cert, key);
  } catch (const SecurityError& e) {
    throw in(key_path, e.what());
  }
  if (!key_ok) throw in(key_path, "not the private key of " + cert_path.string());
  try {
    VerifySmime(permissions_ca, governance);
  } catch (const SecurityError& e) {
    throw in(p.governance(), e.what());
  }
  std::string granted;
  try {
    granted = VerifySmime(permissions_ca, permissions);
  } catch (const SecurityError& e) {
    throw in(permissions_path, e.what());
  }
  const std::string subject = SubjectName(cert);
  if (Unescape(Element(granted, "subject_name")) != subject) {
    throw in(permissions_path, "grants '" + Unescape(Element(granted, "subject_name")) +
                                   "', not this identity's certificate '" + subject + "'");
  }
  const std::time_t not_after = ParseIsoUtc(Element(granted, "not_after"));
  const std::time_t not_before = ParseIsoUtc(Element(granted, "not_before"));
  if (not_after < 0 || not_before < 0) throw in(permissions_path, "no readable validity");
  if (now > not_after) throw in(permissions_path, "expired on " + IsoUtc(not_after) + " UTC");
  if (now < not_before) {
    throw in(permissions_path, "not valid before " + IsoUtc(not_before) + " UTC");
  }
  const auto file = [](const fs::path& path) { return "file://" + path.string(); };
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", file(p.identity_ca())},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", file(cert_path)},
      {"dds.sec.auth.builtin.PKI-DH.private_key", file(key_path)},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", file(p.permissions_ca())},
      {"dds.sec.access.builtin.Access-Permissions.governance", file(p.governance())},
      {"dds.sec.access.builtin.Access-Permissions.permissions", file(permissions_path)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

}  // namespace tentacle::security
