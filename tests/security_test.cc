// DDS Security (#12, docs/security.md): `ralc security init` credentials; a secured stack (frontier
// exploration of two_rooms in lockstep, every process with its component's identity) explores to the
// end while three outsiders join its domain for 10 s:
//  - one without credentials, and one with an identity of another CA, read and write every ralc topic
//    (hostile samples, an e-stop among them): no endpoint of the stack matches theirs, they receive
//    nothing, and the exploration finishes as if they were not there;
//  - one with the stack's own CA and the frontier planner's identity: DDS refuses it writers on the topics
//    the frontier planner may not publish (cmd_vel, control commands, goals) and readers on those it may
//    not read, while what it may read (the global map) does reach it: the stack's data flows to whom
//    the permissions allow;
//  - one with no credentials of its own but a profile from `ralc security profile DIR monitor`: it reads
//    the map and may write nothing.
// Needs the openssl command; skips otherwise.

#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <future>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "components/launch/core/process.h"
#include "tests/support/harness.h"

namespace ralc {
namespace {

using namespace std::chrono_literals;
using ralc::testing::Bin;
using ralc::testing::OutputWatcher;

bool Has(const nlohmann::json& list, const std::string& topic) {
  return std::find(list.begin(), list.end(), topic) != list.end();
}

TEST(Security, ASecuredStackExploresAndOutsidersGetNothing) {
  if (!ralc::testing::Run("/bin/sh", {"-c", "command -v openssl"}, 10).status.success()) {
    GTEST_SKIP() << "needs the openssl command (Debian package openssl)";
  }
  const auto shm_before = ralc::testing::ShmFiles();
  const int domain = ralc::testing::TestDomain(0);
  const std::string d = std::to_string(domain);
  ralc::testing::TempDir dir;
  const std::string sec = dir.path() + "/sec", foreign = dir.path() + "/foreign";
  const auto init = ralc::testing::Run(Bin("ralc"), {"security", "init", sec}, 120);
  ASSERT_TRUE(init.status.success()) << init.output;
  const auto init_foreign = ralc::testing::Run(Bin("ralc"), {"security", "init", foreign, "--identities", "admin"}, 60);
  ASSERT_TRUE(init_foreign.status.success()) << init_foreign.output;

  launch::ChildProcess explore({Bin("ralc"),
                                {"explore", "--plan", "two_rooms", "--method", "frontier", "--lockstep", "--security",
                                 sec, "--domain", d, "--out", dir.path() + "/run"},
                                {}});
  OutputWatcher out(explore);
  ASSERT_FALSE(out.WaitFor(R"(\[explore\] sim +([0-9.]+) s)", 120s).empty()) << out.Text();

  auto probe = [&](std::vector<std::string> args, std::map<std::string, std::string> env = {}) {
    args.insert(args.begin(), {d, "10"});
    return std::async(std::launch::async, [args, env] {
      const auto r = ralc::testing::Run(Bin("tests/security_probe"), args, 60, env);
      const auto j = nlohmann::json::parse(r.stdout_text, nullptr, false);
      return j.is_object() ? j : nlohmann::json{{"error", "no report: " + r.output}};
    });
  };
  auto none = probe({"write"});
  auto other_ca = probe({"write", foreign, "admin"});
  auto planner = probe({"nowrite", sec, "frontier_planner"});
  // The credentials in an XML profile instead (`ralc security profile`), for a program of one's own.
  const std::string monitor_xml = dir.path() + "/monitor.xml";
  const auto made = ralc::testing::Run(Bin("ralc"), {"security", "profile", sec, "monitor", "-o", monitor_xml}, 30);
  ASSERT_TRUE(made.status.success()) << made.output;
  auto by_profile = probe({"nowrite"}, {{"RALC_DDS_PROFILE", monitor_xml}});
  const nlohmann::json outsiders[] = {none.get(), other_ca.get()};
  const nlohmann::json insider = planner.get();
  const nlohmann::json monitor = by_profile.get();
  for (const auto& o : outsiders) {
    SCOPED_TRACE(o.dump());
    ASSERT_FALSE(o.contains("error"));
    EXPECT_GT(o["sent"].get<long>(), 100) << "it did write";
    EXPECT_EQ(o["received"].get<long>(), 0);
    EXPECT_EQ(o["max_readers_matched_by_a_writer"].get<int>(), 0) << "something of the stack read it";
    EXPECT_EQ(o["max_writers_matched_by_a_reader"].get<int>(), 0);
  }
  {
    SCOPED_TRACE(insider.dump());
    ASSERT_FALSE(insider.contains("error"));
    for (const char* t : {"control/cmd_vel", "control/command", "exploration/goal", "slam/pose_graph"}) {
      EXPECT_TRUE(Has(insider["refused_write"], t)) << t;
    }
    EXPECT_FALSE(Has(insider["refused_write"], "exploration/proposals/frontier"));
    EXPECT_TRUE(Has(insider["refused_read"], "sensors/imu"));
    EXPECT_FALSE(Has(insider["refused_read"], "mapping/global_map"));
    EXPECT_TRUE(Has(insider["received_topics"], "mapping/global_map")) << "the stack's map reaches a permitted reader";
  }

  {
    SCOPED_TRACE(monitor.dump());
    ASSERT_FALSE(monitor.contains("error"));
    EXPECT_TRUE(Has(monitor["received_topics"], "mapping/global_map")) << "authenticated through its profile";
    EXPECT_TRUE(Has(monitor["refused_write"], "control/cmd_vel")) << "monitor publishes nothing";
    EXPECT_TRUE(monitor["refused_read"].empty());
  }

  out.Drain(300s);  // to the end of the run
  const auto ended = explore.Wait(60);
  ASSERT_TRUE(ended && ended->code == 0) << out.Text();
  const auto metrics = nlohmann::json::parse(ralc::testing::ReadFile(dir.path() + "/run/metrics.json"), nullptr, false);
  ASSERT_TRUE(metrics.is_object()) << out.Text();
  EXPECT_TRUE(metrics["finished"].get<bool>()) << metrics.dump(1);
  EXPECT_GE(metrics["coverage"].get<double>(), 0.95);
  EXPECT_EQ(metrics["collisions"].get<double>(), 0);
  const std::string log = ralc::testing::ReadFile(dir.path() + "/run/explore.log");
  EXPECT_NE(log.find("DDS Security " + sec), std::string::npos) << log.substr(0, 2000);
  std::printf("secured two_rooms: %.0f s sim, coverage %.3f, mIoU %.3f; outsiders: %s | %s\ninsider: %s\n",
              metrics["duration_s"].get<double>(), metrics["coverage"].get<double>(), metrics["miou"].get<double>(),
              outsiders[0].dump().c_str(), outsiders[1].dump().c_str(), insider.dump().c_str());
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, domain), std::vector<std::string>{});
}

}  // namespace
}  // namespace ralc
