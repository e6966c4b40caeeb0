#include "components/security/core/security.h"

#include <fnmatch.h>
#include <tinyxml2.h>

#include <algorithm>
#include <filesystem>
#include <random>
#include <set>
#include <sstream>

#include "components/common/core/errors.h"
#include "components/common/core/files.h"
#include "components/common/core/topics.h"

namespace ralc::security {
namespace {

namespace fs = std::filesystem;
namespace t = common::topics;
using common::InputError;

std::string N(const t::TopicInfo& info) { return std::string(info.name); }

// What every component's runner does: heartbeats, the simulator's clock and the lockstep acks.
Grant Component(const std::string& name, const std::string& description, std::vector<std::string> publish,
                std::vector<std::string> subscribe) {
  publish.insert(publish.end(), {N(t::kStatus), N(t::kLockstepAck)});
  subscribe.push_back(N(t::kSimClock));
  return Grant{name, description, std::move(publish), std::move(subscribe)};
}

// The topics each component's node publishes and subscribes (its Advertise/Subscribe calls, and the
// checkpoint snapshot responder of pose_graph, mapper, region_manager and explorer).
std::vector<Grant> MakeGrants() {
  const std::string request = N(t::kSnapshotRequest);
  std::vector<Grant> g = {
      Component(
          "sim_bridge", "the simulator (or a robot driver)",
          {N(t::kDepth), N(t::kImu), N(t::kWheel), N(t::kFeatures), N(t::kSimClock), N(t::kGroundTruth), N(t::kCmdVel)},
          {N(t::kCmdVel), N(t::kDepth), N(t::kImu), N(t::kWheel), N(t::kFeatures), N(t::kGroundTruth),
           N(t::kLockstepAck), N(t::kTeleport), N(t::kObstacles)}),
      Component("vio", "visual-inertial odometry", {N(t::kOdometry), N(t::kKeyframe)},
                {N(t::kDepth), N(t::kImu), N(t::kWheel), N(t::kFeatures), N(t::kGroundTruth)}),
      Component("sensing", "depth scans into submaps", {N(t::kSubmap)},
                {N(t::kDepth), N(t::kKeyframe), N(t::kOdometry)}),
      Component("pose_graph", "the pose graph",
                {N(t::kPoseGraph), N(t::kCovarianceReply), N(t::kMarginalizeResult), N(t::kSnapshotReplyPoseGraph)},
                {N(t::kKeyframe), N(t::kCovarianceRequest), N(t::kMarginalizeRequest), request}),
      Component("mapper", "the global map", {N(t::kGlobalMap), N(t::kSnapshotReplyMapper)},
                {N(t::kSubmap), N(t::kKeyframe), N(t::kPoseGraph), N(t::kGroundTruth), request}),
      Component("region_manager", "regions",
                {N(t::kRegions), N(t::kMarginalizeRequest), N(t::kCheckpointSave), N(t::kSnapshotReplyRegionManager)},
                {N(t::kOdometry), N(t::kPoseGraph), N(t::kExplorationState), N(t::kFrontierProposals),
                 N(t::kMarginalizeResult), N(t::kCheckpointEvents), request}),
      Component("frontier_planner", "frontier proposals", {N(t::kFrontierProposals)},
                {N(t::kGlobalMap), N(t::kOdometry), N(t::kPoseGraph), N(t::kRegions), N(t::kGoal),
                 N(t::kExplorationState), N(t::kNavigationStatus), N(t::kCheckpointEvents)}),
      Component("alc_planner", "active loop closure proposals", {N(t::kAlcProposals), N(t::kCovarianceRequest)},
                {N(t::kCovarianceReply), N(t::kGlobalMap), N(t::kOdometry), N(t::kPoseGraph), N(t::kRegions),
                 N(t::kGoal), N(t::kExplorationState), N(t::kNavigationStatus)}),
      Component("pgs_planner", "pose-graph stabilization proposals", {N(t::kPgsProposals)},
                {N(t::kOdometry), N(t::kPoseGraph), N(t::kRegions), N(t::kGoal), N(t::kExplorationState),
                 N(t::kNavigationStatus)}),
      Component("explorer", "the flow chart",
                {N(t::kGoal), N(t::kExplorationState), N(t::kCheckpointRecover), N(t::kTeleport),
                 N(t::kSnapshotReplyExplorer)},
                {N(t::kFrontierProposals), N(t::kAlcProposals), N(t::kPgsProposals), N(t::kGlobalMap), N(t::kOdometry),
                 N(t::kPoseGraph), N(t::kRegions), N(t::kNavigationStatus), N(t::kControlCommand),
                 N(t::kCheckpointEvents), request}),
      Component("navigator", "path following", {N(t::kCmdVel), N(t::kNavigationStatus)},
                {N(t::kGoal), N(t::kGlobalMap), N(t::kOdometry), N(t::kPoseGraph), N(t::kDepth),
                 N(t::kExplorationState), N(t::kControlCommand)}),
      Component("checkpointer", "per-region checkpoints", {N(t::kSnapshotRequest), N(t::kCheckpointEvents)},
                {N(t::kCheckpointSave), N(t::kCheckpointRecover), N(t::kSnapshotReplyPoseGraph),
                 N(t::kSnapshotReplyMapper), N(t::kSnapshotReplyRegionManager), N(t::kSnapshotReplyExplorer)}),
      Component("ros2_bridge", "ROS 2 topics for Nav2 and RViz", {"rt/*"},
                {N(t::kDepth), N(t::kGlobalMap), N(t::kGoal), N(t::kOdometry), N(t::kPoseGraph), N(t::kSimClock)}),
      Component("sim_probe", "the simulator test driver", {N(t::kCmdVel)},
                {N(t::kDepth), N(t::kGroundTruth), N(t::kOdometry), N(t::kKeyframe)}),
      Component("demo_talker", "the demo", {N(t::kDemoChatter)}, {}),
      Component("demo_listener", "the demo", {}, {N(t::kDemoChatter)}),
      Component("container", "the composed stack's own heartbeat (each node has its component's identity)", {}, {}),
      // The tools' roles.
      Grant{"launch", "ralc launch / ralc explore: heartbeats and progress", {}, {"*"}},
      Grant{"monitor", "read-only tools: node, topic, record, view, map export, doctor", {}, {"*"}},
      Grant{"operator", "ralc ctl, ralc teleop", {N(t::kControlCommand)}, {"*"}},
      Grant{"admin", "everything: ralc play, ralc bench, tests", {"*"}, {"*"}},
  };
  for (auto& grant : g) {
    for (auto* list : {&grant.publish, &grant.subscribe}) {
      std::sort(list->begin(), list->end());
      list->erase(std::unique(list->begin(), list->end()), list->end());
    }
  }
  return g;
}

std::string Escape(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Domains(const DocumentOptions& o, const std::string& indent) {
  return indent + "<domains><id_range><min>" + std::to_string(o.domain_min) + "</min><max>" +
         std::to_string(o.domain_max) + "</max></id_range></domains>\n";
}

void CheckDocumentOptions(const DocumentOptions& o) {
  if (o.domain_min < 0 || o.domain_max > 232 || o.domain_min > o.domain_max) {
    throw InputError(
        "", "--domains",
        "a range MIN-MAX inside 0-232, got " + std::to_string(o.domain_min) + "-" + std::to_string(o.domain_max));
  }
  if (o.organization.empty() || o.organization.find_first_of("/,=+<>#;\\\"") != std::string::npos) {
    throw InputError("", "--organization", "letters, digits, spaces, '-', '.' and '_' only");
  }
}

}  // namespace

const std::vector<Grant>& Grants() {
  static const std::vector<Grant> grants = MakeGrants();
  return grants;
}

const Grant& GrantOf(const std::string& identity) {
  for (const auto& g : Grants()) {
    if (g.identity == identity) return g;
  }
  std::string known;
  for (const auto& g : Grants()) known += (known.empty() ? "" : ", ") + g.identity;
  throw InputError("", "--identity", "no identity '" + identity + "' (known: " + known + ")");
}

bool Allows(const Grant& grant, const std::string& topic, bool publish) {
  for (const auto& pattern : publish ? grant.publish : grant.subscribe) {
    if (fnmatch(pattern.c_str(), topic.c_str(), 0) == 0) return true;
  }
  return false;
}

std::string SubjectName(const std::string& identity, const DocumentOptions& options) {
  return "CN=" + identity + ",O=" + options.organization;
}

std::string GovernanceXml(const DocumentOptions& o) {
  CheckDocumentOptions(o);
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<!-- ralc governance (ralc security init): authenticated, access-controlled, encrypted. -->\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
       "     xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
       "omg_shared_ca_governance.xsd\">\n"
       "  <domain_access_rules>\n"
       "    <domain_rule>\n"
    << Domains(o, "      ")
    << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
       "      <enable_join_access_control>true</enable_join_access_control>\n"
       "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
       "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
       "      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>\n"
       "      <topic_access_rules>\n"
       "        <topic_rule>\n"
       "          <topic_expression>*</topic_expression>\n"
       "          <enable_discovery_protection>true</enable_discovery_protection>\n"
       "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
       "          <enable_read_access_control>true</enable_read_access_control>\n"
       "          <enable_write_access_control>true</enable_write_access_control>\n"
       "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
       "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
       "        </topic_rule>\n"
       "      </topic_access_rules>\n"
       "    </domain_rule>\n"
       "  </domain_access_rules>\n"
       "</dds>\n";
  return x.str();
}

std::string PermissionsXml(const Grant& grant, const DocumentOptions& o) {
  CheckDocumentOptions(o);
  std::ostringstream x;
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<!-- ralc permissions of '"
    << Escape(grant.identity) << "' (" << Escape(grant.description)
    << "; ralc security init). -->\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
       "     xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
       "omg_shared_ca_permissions.xsd\">\n"
       "  <permissions>\n"
       "    <grant name=\""
    << Escape(grant.identity) << "\">\n"
    << "      <subject_name>" << Escape(SubjectName(grant.identity, o)) << "</subject_name>\n"
    << "      <validity><not_before>" << o.not_before << "</not_before><not_after>" << o.not_after
    << "</not_after></validity>\n";
  if (!grant.publish.empty() || !grant.subscribe.empty()) {
    x << "      <allow_rule>\n" << Domains(o, "        ");
    for (const bool publish : {true, false}) {
      const auto& topics = publish ? grant.publish : grant.subscribe;
      if (topics.empty()) continue;
      const char* tag = publish ? "publish" : "subscribe";
      x << "        <" << tag << ">\n          <topics>\n";
      for (const auto& topic : topics) x << "            <topic>" << Escape(topic) << "</topic>\n";
      x << "          </topics>\n        </" << tag << ">\n";
    }
    x << "      </allow_rule>\n";
  }
  x << "      <default>DENY</default>\n"
       "    </grant>\n"
       "  </permissions>\n"
       "</dds>\n";
  return x.str();
}

std::string SecureProfileXml(const std::string& base_xml, const std::map<std::string, std::string>& properties,
                             const std::string& participant_profile) {
  namespace x = tinyxml2;
  x::XMLDocument doc;
  if (doc.Parse(base_xml.c_str(), base_xml.size()) != x::XML_SUCCESS) {
    throw InputError("", "", std::string("the base profile does not parse: ") + doc.ErrorStr());
  }
  x::XMLElement* profiles = doc.RootElement() != nullptr ? doc.RootElement()->FirstChildElement("profiles") : nullptr;
  if (profiles == nullptr) throw InputError("", "", "the base profile has no <dds><profiles>");
  // The shared-memory transport ids.
  std::set<std::string> shm;
  if (auto* list = profiles->FirstChildElement("transport_descriptors")) {
    for (auto* d = list->FirstChildElement("transport_descriptor"); d != nullptr;
         d = d->NextSiblingElement("transport_descriptor")) {
      const auto* id = d->FirstChildElement("transport_id");
      const auto* type = d->FirstChildElement("type");
      if (id != nullptr && type != nullptr && type->GetText() != nullptr && std::string(type->GetText()) == "SHM" &&
          id->GetText() != nullptr) {
        shm.insert(id->GetText());
      }
    }
  }
  x::XMLElement* participant = nullptr;
  for (auto* p = profiles->FirstChildElement("participant"); p != nullptr; p = p->NextSiblingElement("participant")) {
    const char* name = p->Attribute("profile_name");
    if (name != nullptr && participant_profile == name) participant = p;
  }
  if (participant == nullptr) {
    throw InputError("", participant_profile, "the base profile has no participant profile of that name");
  }
  x::XMLElement* rtps = participant->FirstChildElement("rtps");
  if (rtps == nullptr) rtps = participant->InsertNewChildElement("rtps");
  if (auto* transports = rtps->FirstChildElement("userTransports")) {
    for (auto* t = transports->FirstChildElement("transport_id"); t != nullptr;) {
      auto* next = t->NextSiblingElement("transport_id");
      if (t->GetText() != nullptr && shm.count(t->GetText()) != 0) transports->DeleteChild(t);
      t = next;
    }
    if (transports->FirstChildElement("transport_id") == nullptr) {
      throw InputError("", "userTransports", "the base profile has no transport but shared memory");
    }
  }
  if (auto* old = rtps->FirstChildElement("propertiesPolicy")) rtps->DeleteChild(old);
  x::XMLElement* list = rtps->InsertNewChildElement("propertiesPolicy")->InsertNewChildElement("properties");
  for (const auto& [name, value] : properties) {
    x::XMLElement* property = list->InsertNewChildElement("property");
    property->InsertNewChildElement("name")->SetText(name.c_str());
    property->InsertNewChildElement("value")->SetText(value.c_str());
  }
  doc.RootElement()->InsertFirstChild(
      doc.NewComment(" Written by `ralc security profile`: DDS Security on, UDP only (docs/security.md). "));
  x::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

std::vector<std::string> IdentitiesIn(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir + "/identities", ec)) {
    if (fs::is_regular_file(e.path() / "cert.pem")) out.push_back(e.path().filename().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::map<std::string, std::string> ParticipantProperties(const std::string& dir, const std::string& identity) {
  const Layout l{fs::absolute(dir).lexically_normal().string()};
  if (!fs::is_directory(l.dir))
    throw InputError(dir, "", "security directory not found (make one: ralc security init DIR)");
  for (const auto& f : {l.ca_cert(), l.governance()}) {
    if (!fs::is_regular_file(f)) throw InputError(f, "", "missing from the security directory (ralc security init)");
  }
  for (const auto& f : {l.cert(identity), l.key(identity), l.permissions(identity)}) {
    if (fs::is_regular_file(f)) continue;
    std::string have;
    for (const auto& i : IdentitiesIn(l.dir)) have += (have.empty() ? "" : ", ") + i;
    throw InputError(
        f, "", "no identity '" + identity + "' in " + l.dir + " (it has: " + (have.empty() ? "none" : have) + ")");
  }
  const std::string file = "file://";  // Fast DDS reads file://PATH (an absolute PATH: file:///...)
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", file + l.ca_cert()},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", file + l.cert(identity)},
      {"dds.sec.auth.builtin.PKI-DH.private_key", file + l.key(identity)},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca", file + l.ca_cert()},
      {"dds.sec.access.builtin.Access-Permissions.governance", file + l.governance()},
      {"dds.sec.access.builtin.Access-Permissions.permissions", file + l.permissions(identity)},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

InitReport Init(const InitOptions& options, CommandRunner run) {
  CheckDocumentOptions(options.documents);
  if (options.dir.empty()) throw InputError("", "DIR", "must not be empty");
  if (options.days <= 0) throw InputError("", "--days", "must be > 0");
  const Layout l{fs::absolute(options.dir).lexically_normal().string()};
  if (fs::exists(l.ca_cert()) && !options.force) {
    throw InputError(l.ca_cert(), "",
                     "a CA exists already (identities it signed would stop matching a new one); pass --force to "
                     "replace the whole directory's credentials");
  }
  std::vector<std::string> identities = options.identities;
  if (identities.empty()) {
    for (const auto& g : Grants()) identities.push_back(g.identity);
  }
  for (const auto& i : identities) GrantOf(i);  // InputError for an unknown one

  InitReport report;
  const auto openssl = [&](std::vector<std::string> args) {
    args.insert(args.begin(), "openssl");
    std::string output;
    const int rc = run(args, &output);
    if (rc != 0) {
      std::string cmd;
      for (const auto& a : args) cmd += (cmd.empty() ? "" : " ") + a;
      throw InputError("", "openssl", "'" + cmd + "' failed (exit " + std::to_string(rc) + "): " + output);
    }
  };
  const std::string days = std::to_string(options.days);
  const std::string org = options.documents.organization;
  std::mt19937_64 rng{std::random_device{}()};
  const auto serial = [&] {
    char buf[32];
    std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(rng() >> 1));
    return std::string(buf);
  };
  if (options.force) {
    std::error_code ec;  // what the old CA signed goes with it
    fs::remove_all(l.dir + "/identities", ec);
    for (const char* f : {"/ca.pem", "/ca.key", "/governance.xml", "/governance.p7s"}) fs::remove(l.dir + f, ec);
  }
  if (!fs::exists(l.dir)) {  // a directory of its own: readable by its owner only (an existing one is left as it is)
    fs::create_directories(l.dir);
    fs::permissions(l.dir, fs::perms::owner_all, fs::perm_options::replace);
  }
  // The CA: EC P-256 (ECDSA-SHA256, what PKI-DH signs with), self-signed.
  openssl({"req", "-x509", "-new", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes", "-keyout",
           l.ca_key(), "-out", l.ca_cert(), "-days", days, "-sha256", "-subj", "/O=" + org + "/CN=" + org + " CA",
           "-set_serial", serial()});
  const auto sign = [&](const std::string& xml_path, const std::string& p7s_path) {
    openssl(
        {"smime", "-sign", "-in", xml_path, "-text", "-out", p7s_path, "-signer", l.ca_cert(), "-inkey", l.ca_key()});
  };
  common::ReplaceFile(l.dir + "/governance.xml", GovernanceXml(options.documents));
  sign(l.dir + "/governance.xml", l.governance());
  for (const auto& identity : identities) {
    const std::string d = l.identity_dir(identity);
    fs::create_directories(d);
    const std::string csr = d + "/cert.csr";
    openssl({"req", "-new", "-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-nodes", "-keyout",
             l.key(identity), "-out", csr, "-subj", "/O=" + org + "/CN=" + identity});
    openssl({"x509", "-req", "-in", csr, "-CA", l.ca_cert(), "-CAkey", l.ca_key(), "-out", l.cert(identity), "-days",
             days, "-sha256", "-set_serial", serial()});
    fs::remove(csr);
    // Keys readable by their owner only (openssl writes them 0600 already; the certificates may be public).
    fs::permissions(l.key(identity), fs::perms::owner_read | fs::perms::owner_write);
    common::ReplaceFile(d + "/permissions.xml", PermissionsXml(GrantOf(identity), options.documents));
    sign(d + "/permissions.xml", l.permissions(identity));
    report.identities.push_back(identity);
  }
  fs::permissions(l.ca_key(), fs::perms::owner_read | fs::perms::owner_write);
  return report;
}

}  // namespace ralc::security
