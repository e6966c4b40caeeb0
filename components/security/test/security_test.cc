#include "components/security/core/security.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "components/common/core/errors.h"
#include "components/common/core/topics.h"
#include "components/launch/core/process.h"
#include "tests/support/harness.h"

namespace ralc::security {
namespace {

namespace fs = std::filesystem;

int RunCommand(const std::vector<std::string>& argv, std::string* output) {
  const auto r = launch::RunToCompletion(launch::SpawnSpec{argv[0], {argv.begin() + 1, argv.end()}, {}}, 60);
  *output = r.output;
  return r.status.success() ? 0 : (r.status.code == 0 ? 1 : r.status.code);
}

bool HaveOpenssl() {
  std::string out;
  try {
    return RunCommand({"openssl", "version"}, &out) == 0;
  } catch (const std::exception&) {
    return false;
  }
}

TEST(Grants, NameOnlyRalcTopicsAndCoverWhatEveryRunnerDoes) {
  std::set<std::string> topics;
  for (const auto& t : common::topics::kAllTopics) topics.insert(std::string(t.name));
  std::set<std::string> identities;
  for (const auto& g : Grants()) {
    EXPECT_TRUE(identities.insert(g.identity).second) << g.identity << " twice";
    for (const auto* list : {&g.publish, &g.subscribe}) {
      for (const auto& topic : *list) {
        const bool pattern = topic.find('*') != std::string::npos;
        EXPECT_TRUE(pattern || topics.count(topic) != 0) << g.identity << ": " << topic << " is no ralc topic";
      }
    }
  }
  for (const char* c : {"sim_bridge", "vio", "sensing", "pose_graph", "mapper", "region_manager", "frontier_planner",
                        "alc_planner", "pgs_planner", "explorer", "navigator", "checkpointer"}) {
    const Grant& g = GrantOf(c);
    EXPECT_TRUE(Allows(g, "system/status", true)) << c;
    EXPECT_TRUE(Allows(g, "sim/lockstep_ack", true)) << c;
    EXPECT_TRUE(Allows(g, "sim/clock", false)) << c;
  }
  // Least privilege: only the navigator (and the simulator's own drivers) command the base; only the
  // operator role sends control commands.
  for (const auto& g : Grants()) {
    if (g.identity != "navigator" && g.identity != "sim_bridge" && g.identity != "sim_probe" && g.identity != "admin") {
      EXPECT_FALSE(Allows(g, "control/cmd_vel", true)) << g.identity;
    }
    if (g.identity != "operator" && g.identity != "admin") {
      EXPECT_FALSE(Allows(g, "control/command", true)) << g.identity;
    }
  }
  EXPECT_TRUE(Allows(GrantOf("ros2_bridge"), "rt/map", true));
  EXPECT_FALSE(Allows(GrantOf("monitor"), "exploration/goal", true));
  EXPECT_TRUE(Allows(GrantOf("monitor"), "exploration/goal", false));
  try {
    GrantOf("intruder");
    ADD_FAILURE();
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("known: sim_bridge"), std::string::npos) << e.what();
  }
}

TEST(Documents, GovernanceEncryptsAndPermissionsListTheGrant) {
  DocumentOptions o;
  o.domain_min = 3, o.domain_max = 9;
  const std::string gov = GovernanceXml(o);
  for (const char* want :
       {"<allow_unauthenticated_participants>false</allow_unauthenticated_participants>",
        "<enable_join_access_control>true</enable_join_access_control>",
        "<discovery_protection_kind>ENCRYPT</discovery_protection_kind>",
        "<data_protection_kind>ENCRYPT</data_protection_kind>",
        "<enable_write_access_control>true</enable_write_access_control>", "<min>3</min><max>9</max>"}) {
    EXPECT_NE(gov.find(want), std::string::npos) << want;
  }
  const std::string perm = PermissionsXml(GrantOf("vio"), o);
  EXPECT_NE(perm.find("<subject_name>CN=vio,O=ralc</subject_name>"), std::string::npos) << perm;
  const auto publish = perm.find("<publish>"), subscribe = perm.find("<subscribe>");
  ASSERT_NE(publish, std::string::npos);
  ASSERT_NE(subscribe, std::string::npos);
  const auto odometry = perm.find("<topic>slam/odometry</topic>"), imu = perm.find("<topic>sensors/imu</topic>");
  EXPECT_TRUE(publish < odometry && odometry < subscribe) << perm;
  EXPECT_GT(imu, subscribe) << perm;
  EXPECT_EQ(perm.find("control/cmd_vel"), std::string::npos);
  EXPECT_NE(perm.find("<default>DENY</default>"), std::string::npos);
  // A grant with nothing allowed has no allow rule (the schema wants topics in one).
  EXPECT_EQ(PermissionsXml(Grant{"nobody", "", {}, {}}, o).find("allow_rule"), std::string::npos);
  o.domain_max = 300;
  EXPECT_THROW(GovernanceXml(o), common::InputError);
  o.domain_max = 9, o.organization = "a,b";
  EXPECT_THROW(PermissionsXml(GrantOf("vio"), o), common::InputError);
}

TEST(SecureProfile, AddsThePropertiesAndLeavesSharedMemoryOut) {
  const std::string base = ralc::testing::ReadFile(ralc::testing::SourcePath("deploy/profiles/localhost.xml"));
  ASSERT_NE(base.find("ralc_shm"), std::string::npos);
  const std::string xml = SecureProfileXml(base, {{"dds.sec.auth.plugin", "builtin.PKI-DH"}, {"a&b", "<c>"}});
  const auto participant = xml.find("<participant profile_name=\"ralc_participant\"");
  const auto policy = xml.find("<propertiesPolicy>");
  ASSERT_NE(participant, std::string::npos);
  EXPECT_GT(policy, participant) << xml;
  EXPECT_NE(xml.find("<name>dds.sec.auth.plugin</name>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<value>builtin.PKI-DH</value>"), std::string::npos);
  EXPECT_NE(xml.find("<name>a&amp;b</name>"), std::string::npos) << "escaped";
  EXPECT_EQ(xml.find("<transport_id>ralc_shm</transport_id>", participant), std::string::npos) << xml;
  EXPECT_NE(xml.find("<transport_id>ralc_udp_localhost</transport_id>", participant), std::string::npos);
  EXPECT_EQ(xml.rfind("<?xml", 0), 0u) << "the declaration stays first";
  EXPECT_THROW(SecureProfileXml("<dds><profiles/></dds>", {}), common::InputError);
  EXPECT_THROW(SecureProfileXml("not xml <", {}), common::InputError);
}

TEST(Init, MakesACaIdentitiesAndSignedDocumentsThatOpensslVerifies) {
  if (!HaveOpenssl()) GTEST_SKIP() << "needs the openssl command (Debian package openssl)";
  ralc::testing::TempDir tmp;
  InitOptions o;
  o.dir = tmp.path() + "/sec";
  o.identities = {"vio", "monitor"};
  o.days = 30;
  const InitReport r = Init(o, RunCommand);
  EXPECT_EQ(r.identities, (std::vector<std::string>{"vio", "monitor"}));
  const Layout l{o.dir};
  std::string out;
  ASSERT_EQ(RunCommand({"openssl", "verify", "-CAfile", l.ca_cert(), l.cert("vio")}, &out), 0) << out;
  ASSERT_EQ(RunCommand({"openssl", "x509", "-in", l.cert("vio"), "-noout", "-subject", "-nameopt", "RFC2253"}, &out),
            0);
  EXPECT_NE(out.find("subject=" + SubjectName("vio", o.documents)), std::string::npos) << out;
  ASSERT_EQ(RunCommand({"openssl", "smime", "-verify", "-in", l.permissions("vio"), "-CAfile", l.ca_cert()}, &out), 0)
      << out;
  EXPECT_NE(out.find("<topic>slam/odometry</topic>"), std::string::npos) << out;
  ASSERT_EQ(RunCommand({"openssl", "smime", "-verify", "-in", l.governance(), "-CAfile", l.ca_cert()}, &out), 0) << out;
  EXPECT_EQ(fs::status(l.key("vio")).permissions() & (fs::perms::group_all | fs::perms::others_all), fs::perms::none);
  EXPECT_EQ(IdentitiesIn(o.dir), (std::vector<std::string>{"monitor", "vio"}));

  const auto props = ParticipantProperties(o.dir, "vio");
  EXPECT_EQ(props.at("dds.sec.auth.plugin"), "builtin.PKI-DH");
  EXPECT_EQ(props.at("dds.sec.crypto.plugin"), "builtin.AES-GCM-GMAC");
  EXPECT_EQ(props.at("dds.sec.access.builtin.Access-Permissions.permissions"), "file://" + l.permissions("vio"));
  try {
    ParticipantProperties(o.dir, "mapper");
    ADD_FAILURE();
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("it has: monitor, vio"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParticipantProperties(tmp.path() + "/none", "vio"), common::InputError);

  // A second init keeps the CA unless forced; forced, the old certificates no longer verify.
  const std::string old_cert = tmp.Write("old.pem", ralc::testing::ReadFile(l.cert("vio")));
  EXPECT_THROW(Init(o, RunCommand), common::InputError);
  o.force = true;
  o.identities = {"mapper"};
  Init(o, RunCommand);
  EXPECT_NE(RunCommand({"openssl", "verify", "-CAfile", l.ca_cert(), old_cert}, &out), 0) << out;
  EXPECT_EQ(IdentitiesIn(o.dir), (std::vector<std::string>{"mapper"})) << "the old CA's identities went with it";
  o.identities = {"intruder"};
  EXPECT_THROW(Init(o, RunCommand), common::InputError);
}

}  // namespace
}  // namespace ralc::security
