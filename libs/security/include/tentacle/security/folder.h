// A security folder: the two certificate authorities (identities, and a separate one for
// permissions: CVE-2023-24010 lets a participant sign its own permissions when one CA does
// both), the signed governance document, and one identity (certificate, key, signed
// permissions) per process. `tentaclectl security init/add` makes it; every executable's
// `--security DIR` reads it through ParticipantProperties(), which checks each file the way the
// DDS Security plugins will and names the one that is wrong. docs/security.md describes the
// layout, what goes to which host, and rotation.
//
//   DIR/identity_ca.pem            every host
//   DIR/permissions_ca.pem         every host
//   DIR/governance.xml, .p7s       every host (the .p7s is what is read; signed by the permissions
//   CA) DIR/private/identity_ca.key    the operator only (0600, folder 0700): issues identities
//   DIR/private/permissions_ca.key the operator only: signs governance and permissions
//   DIR/identities/NAME/cert.pem, key.pem (0600), permissions.xml, permissions.p7s
//                                  the host that runs NAME
#pragma once

#include <ctime>
#include <string>
#include <utility>
#include <vector>

#include "tentacle/security/pki.h"

namespace tentacle::security {

/// One process's grant: the identity's name (its node name, or the name given with --identity)
/// and the topics it may write and read.
struct Grant {
  std::string name;
  std::vector<std::string> publish, subscribe;
};

/// The grants of the shipped processes, after the topic table (who writes and who reads each
/// topic, docs/architecture.md): sensing, control, actuation, detection, haptics, monitor,
/// session, record, web, tentaclectl, bench-transport. Only control may write the velocity command,
/// only actuation the motor state, and so on; every process may write its own health reports.
const std::vector<Grant>& ShippedGrants();
/// The shipped grant for an executable ("tentacle-sensing" or a path to it), named `name`;
/// false for an executable without DDS (the simulators) or one this table does not know.
bool GrantForExecutable(const std::string& command, const std::string& name, Grant* grant);
/// Executables that join no domain (the simulated devices).
bool JoinsNoDomain(const std::string& command);

/// The governance document: every domain 0..232, no unauthenticated participant, join access
/// control, discovery and liveliness encrypted, every topic (the statistics topics too) with read
/// and write access control and its data and metadata (submessages) encrypted; no whole-message
/// RTPS protection on top (docs/security.md says why).
std::string GovernanceXml();
/// A permissions document of one grant for the certificate `subject` (SubjectName()), valid
/// over [not_before, not_after], default DENY.
std::string PermissionsXml(const Grant& grant, const std::string& subject, std::time_t not_before,
                           std::time_t not_after);

/// Creates `dir` (refusing one that already holds a security folder: its identities are
/// deployed) with both CAs, the governance document and an identity for each grant, valid
/// `days` days. Keys are written 0600.
void InitFolder(const std::string& dir, const std::vector<Grant>& grants, int days = 3650);
/// Adds (or replaces: rotation) the identity of `grant` in an initialised folder.
void AddIdentity(const std::string& dir, const Grant& grant, int days = 3650);
/// `t` as the documents write it: "2036-12-22T10:04:20" (UTC).
std::string IsoUtc(std::time_t t);

/// The identities of a folder, by name.
std::vector<std::string> IdentitiesOf(const std::string& dir);

/// The Fast DDS participant properties of identity `name` in `dir` (authentication PKI-DH,
/// access control Access-Permissions, cryptography AES-GCM-GMAC), after checking every file at
/// `now`: present and readable; the certificate issued by the identity CA and valid; the key
/// its own; the governance and permissions signed by the permissions CA, which must not be the
/// identity CA; the permissions naming this certificate's subject and valid. SecurityError
/// naming the file and what is wrong; never properties of a folder that would not work.
std::vector<std::pair<std::string, std::string>> ParticipantProperties(const std::string& dir,
                                                                       const std::string& name,
                                                                       std::time_t now);

}  // namespace tentacle::security
