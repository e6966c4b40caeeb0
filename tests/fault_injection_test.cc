// Fault injection, the short CI version of `ralc bench faults` (issue #12; docs/faults.md): R-ALC on
// two_rooms in lockstep, undisturbed once, then with one process SIGKILLed per run at a seeded random sim
// time; the launcher restarts it, it joins the running stack, and the exploration finishes with its
// coverage and every region it had completed. The long version (>= 20 runs over every process) is
// `ralc bench faults --runs 20` (docs/benchmarks.md).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/support/harness.h"

namespace ralc {
namespace {

using ralc::testing::Bin;
using ralc::testing::ReadFile;
using ralc::testing::TempDir;
using ralc::testing::TestDomain;

TEST(FaultInjection, KilledProcessesAreRestartedAndTheExplorationFinishes) {
  TempDir dir;
  const std::string out = dir.path() + "/faults";
  const auto shm_before = ralc::testing::ShmFiles();
  // Small regions, so that two_rooms has several to lose. Fault seed 10 draws each of the three once: the
  // explorer at about 80 s, the vio at 175 s, the navigator at 38 s.
  std::vector<std::string> args = {"bench",        "faults", "--plan",      "two_rooms",
                                   "--method",     "ralc",   "--runs",      "3",
                                   "--fault-seed", "10",     "--processes", "vio,navigator,explorer",
                                   "--out",        out,      "--domain",    std::to_string(TestDomain())};
  for (const auto& a : ralc::testing::SmallRegionArgs()) args.push_back(a);
  const auto r = ralc::testing::Run(Bin("ralc"), args, 900);
  std::printf("%s", r.output.c_str());
  const auto s = nlohmann::json::parse(ReadFile(out + "/summary.json"));
  std::printf("%s\n", ReadFile(out + "/report.md").c_str());
  EXPECT_EQ(r.status.code, 0) << r.output;
  ASSERT_EQ(s["runs"].size(), 3u);
  EXPECT_EQ(s["passed"].get<int>(), 3);
  for (const auto& run : s["runs"]) {
    const auto m = nlohmann::json::parse(ReadFile(run["dir"].get<std::string>() + "/metrics.json"));
    const std::string process = run["process"].get<std::string>();
    EXPECT_TRUE(m["finished"].get<bool>()) << process;
    EXPECT_GE(m["coverage"].get<double>(), 0.95) << process;
    ASSERT_EQ(m["faults"].size(), 1u);
    EXPECT_TRUE(m["faults"][0]["killed"].get<bool>()) << process;
    EXPECT_GE(m["restarts_by_process"].value(process, 0), 1) << process;
    EXPECT_GE(m["regions_completed"].get<int>(), m["faults"][0]["regions_completed_before"].get<int>()) << process;
    // The restarted process said so, and the explore log has the launcher's restart.
    const std::string log = ReadFile(run["dir"].get<std::string>() + "/explore.log");
    EXPECT_NE(log.find("restarting " + process), std::string::npos) << process;
    EXPECT_NE(log.find("restart 1: joined the running stack"), std::string::npos) << process;
  }
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, TestDomain()), std::vector<std::string>{});
}

}  // namespace
}  // namespace ralc
