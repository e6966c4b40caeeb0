#pragma once

// DDS Security for a ralc stack (docs/security.md): what `ralc security init DIR` writes, and the
// participant properties that turn Fast DDS's builtin plugins on for one identity of DIR.
//
// DIR holds one certificate authority (ca.pem, ca.key: it signs the identities and, as permissions CA,
// the governance and permissions documents), a governance document (governance.xml, signed
// governance.p7s: authentication required, discovery, liveliness and every topic's metadata and data
// encrypted, join, read and write access controlled), and per identity (identities/NAME/): a key
// (key.pem), a certificate (cert.pem, subject "CN=NAME,O=ORG") and its permissions (permissions.xml,
// signed permissions.p7s: the topics NAME may publish and subscribe, default deny). The identities are
// the components (each with the topics its code publishes and subscribes) and the tools' roles
// (launch, monitor, operator, admin).

#include <map>
#include <string>
#include <vector>

namespace ralc::security {

// What one identity may do: topic names or fnmatch patterns ("rt/*").
struct Grant {
  std::string identity;
  std::string description;
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
};

// Every identity `ralc security init` makes, components first, then the tools' roles.
const std::vector<Grant>& Grants();
// The grant of `identity`; InputError listing the known ones when there is none.
const Grant& GrantOf(const std::string& identity);
// True when `identity` may publish (or subscribe to) `topic`, as the permissions document says.
bool Allows(const Grant& grant, const std::string& topic, bool publish);

struct DocumentOptions {
  int domain_min = 0, domain_max = 232;            // the domains the documents cover
  std::string organization = "ralc";               // O= of every subject
  std::string not_before = "2026-01-01T00:00:00";  // permissions validity (UTC, xs:dateTime)
  std::string not_after = "2036-01-01T00:00:00";
};

// The subject name of an identity's certificate, as the permissions document names it.
std::string SubjectName(const std::string& identity, const DocumentOptions& options);
// The governance document: unauthenticated participants refused; join access control; discovery,
// liveliness and RTPS messages encrypted; every topic ("*") with discovery and liveliness protection,
// read and write access control, metadata and data encrypted (AES-GCM).
std::string GovernanceXml(const DocumentOptions& options);
// The permissions document of one identity.
std::string PermissionsXml(const Grant& grant, const DocumentOptions& options);

// Paths inside a security directory.
struct Layout {
  std::string dir;
  std::string ca_cert() const { return dir + "/ca.pem"; }
  std::string ca_key() const { return dir + "/ca.key"; }
  std::string governance() const { return dir + "/governance.p7s"; }
  std::string identity_dir(const std::string& identity) const { return dir + "/identities/" + identity; }
  std::string cert(const std::string& identity) const { return identity_dir(identity) + "/cert.pem"; }
  std::string key(const std::string& identity) const { return identity_dir(identity) + "/key.pem"; }
  std::string permissions(const std::string& identity) const { return identity_dir(identity) + "/permissions.p7s"; }
};

// The DomainParticipant properties enabling the builtin PKI-DH authentication, Access-Permissions access
// control and AES-GCM-GMAC cryptography with `identity` of `dir`. InputError naming the missing file (and
// the identities `dir` has) when one is missing.
std::map<std::string, std::string> ParticipantProperties(const std::string& dir, const std::string& identity);
// A Fast DDS XML profile for a program that is not a ralc component (or to pin the credentials into a
// file): `base_xml` (a profile file's text, e.g. deploy/profiles/localhost.xml) with `properties` (from
// ParticipantProperties) added to the participant profile `participant_profile` as its
// <propertiesPolicy>, and the shared-memory transports left out of its <userTransports> (with security,
// UDP only: see participant.cc). InputError when the text does not parse or lacks that profile.
std::string SecureProfileXml(const std::string& base_xml, const std::map<std::string, std::string>& properties,
                             const std::string& participant_profile = "ralc_participant");
// The identities `dir` holds (those with a certificate).
std::vector<std::string> IdentitiesIn(const std::string& dir);

// Runs a command (argv[0] looked up on PATH) to completion; returns its exit code, `output` both streams.
using CommandRunner = int (*)(const std::vector<std::string>& argv, std::string* output);

struct InitOptions {
  std::string dir;
  DocumentOptions documents;
  int days = 3650;                      // certificate validity
  std::vector<std::string> identities;  // empty: every grant's
  bool force = false;                   // replace an existing directory's files (a new CA)
};
struct InitReport {
  std::vector<std::string> identities;  // made, in order
};
// Writes DIR as above with the `openssl` command (run by `run`). InputError when DIR already has a CA and
// not `force`, for an unknown identity, or when openssl fails (its output in the message).
InitReport Init(const InitOptions& options, CommandRunner run);

}  // namespace ralc::security
