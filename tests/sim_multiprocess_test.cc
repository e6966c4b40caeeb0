// The simulator as a process: lockstep runs are reproducible bit for bit, free running follows the
// real-time factor, and teleports / obstacles sent over DDS take effect.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "components/common/core/clock.h"
#include "components/common/core/topics.h"
#include "components/common/dds/pubsub.h"
#include "tests/support/harness.h"
#include "tests/support/latest.h"

namespace ralc {
namespace {

using namespace std::chrono_literals;
using ralc::testing::Bin;
using ralc::testing::SourcePath;
using ralc::testing::TempDir;
using ralc::testing::TestDomain;

std::string LockstepStack(const TempDir& dir, const std::string& csv, int seed) {
  return dir.Write("stack_" + std::to_string(seed) + "_" + std::to_string(csv.size()) + ".yaml",
                   "processes:\n"
                   "  - name: sim_probe\n    component: sim_probe\n    config: " +
                       SourcePath("deploy/config/sim_probe.yaml") +
                       "\n    args: [\"--lockstep\", \"--set\", \"duration_s=15\", \"--set\", \"trajectory_csv=" + csv +
                       "\"]\n    shutdown_on_exit: true\n"
                       "  - name: sim_bridge\n    component: sim_bridge\n    config: " +
                       SourcePath("deploy/config/sim_bridge.lockstep.yaml") +
                       "\n    args: [\"--set\", \"sim.seed=" + std::to_string(seed) + "\"]\n");
}

TEST(SimProcess, LockstepRunsWithTheSameSeedAreByteIdentical) {
  TempDir dir;
  const auto shm_before = ralc::testing::ShmFiles();
  std::vector<std::string> csvs;
  for (int run = 0; run < 2; ++run) {
    const std::string csv = dir.path() + "/traj_" + std::to_string(run) + ".csv";
    const auto r = ralc::testing::Run(
        Bin("ralc"),
        {"launch", LockstepStack(dir, csv, 7), "--domain", std::to_string(TestDomain(run)), "--max-runtime", "90"},
        120);
    ASSERT_EQ(r.status.code, 0) << r.output;
    EXPECT_NE(r.output.find("waiting for lockstep acks"), std::string::npos) << r.output;
    csvs.push_back(ralc::testing::ReadFile(csv));
  }
  const auto lines = ralc::testing::Lines(csvs[0]);
  // 15 s of sim time at 50 Hz ground truth, plus the header.
  EXPECT_GE(lines.size(), 750u);
  EXPECT_LE(lines.size(), 760u);
  EXPECT_TRUE(csvs[0] == csvs[1]) << "two lockstep runs with seed 7 differ";
  // The robot moved: the last pose is not the first.
  EXPECT_NE(lines[1].substr(lines[1].find(',')), lines.back().substr(lines.back().find(',')));
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, TestDomain(0)), std::vector<std::string>{});
}

using ralc::testing::Latest;

TEST(SimProcess, TeleportAndObstaclesOverDdsAndRealTimeFactor) {
  const int domain = TestDomain(2);
  launch::ChildProcess sim({Bin("ralc_sim_bridge"),
                            {"--domain", std::to_string(domain), "--set", "real_time_factor=4", "--set",
                             "sim.dock=[5.73, 3.73, 0.0]", "--max-runtime", "60"},
                            {}});
  dds::Participant p(dds::ParticipantOptions{"test", domain, dds::ResolveProfileFile("")});
  Latest<ralc_msgs::PoseStamped2D> gt;
  Latest<ralc_msgs::DepthScan> depth;
  Latest<ralc_msgs::SimClock> clock;
  dds::Subscriber<ralc_msgs::PoseStamped2D> gt_sub(p, common::topics::kGroundTruth,
                                                   [&](const ralc_msgs::PoseStamped2D& m) { gt.Set(m); });
  dds::Subscriber<ralc_msgs::DepthScan> depth_sub(p, common::topics::kDepth,
                                                  [&](const ralc_msgs::DepthScan& m) { depth.Set(m); });
  dds::Subscriber<ralc_msgs::SimClock> clock_sub(p, common::topics::kSimClock,
                                                 [&](const ralc_msgs::SimClock& m) { clock.Set(m); });
  dds::Publisher<ralc_msgs::SimTeleport> teleport(p, common::topics::kTeleport);
  dds::Publisher<ralc_msgs::SimObstacle> obstacles(p, common::topics::kObstacles);
  ASSERT_TRUE(teleport.WaitForMatched(1, 20s));
  ASSERT_TRUE(obstacles.WaitForMatched(1, 20s));

  // Real-time factor 4: 2 s of wall time is ~8 s of sim time.
  const auto c0 = clock.WaitFor([](const ralc_msgs::SimClock&) { return true; });
  const auto w0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(2s);
  const auto c1 = clock.WaitFor([](const ralc_msgs::SimClock&) { return true; });
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
  const double rtf = common::NsToSeconds(c1.sim_time_ns() - c0.sim_time_ns()) / wall;
  EXPECT_NEAR(rtf, 4.0, 0.6);

  // Teleport to the living room, facing east (+x).
  ralc_msgs::SimTeleport t;
  t.pose().x(2.0);
  t.pose().y(3.0);
  t.pose().yaw(0.0);
  ASSERT_TRUE(teleport.Write(t));
  const auto at = gt.WaitFor([](const ralc_msgs::PoseStamped2D& m) { return std::abs(m.pose().x() - 2.0) < 1e-6; });
  EXPECT_NEAR(at.pose().y(), 3.0, 1e-6);

  // An obstacle 1 m ahead of the depth camera shows in the middle ray.
  auto middle = [](const ralc_msgs::DepthScan& s) { return s.ranges()[s.ranges().size() / 2]; };
  ralc_msgs::SimObstacle o;
  o.action(ralc_msgs::OBSTACLE_ADD);
  o.id(1);
  o.pose().x(2.0 + 0.12 + 1.0 + 0.1);
  o.pose().y(3.0);
  o.half_width_m(0.1);
  o.half_height_m(0.3);
  ASSERT_TRUE(obstacles.Write(o));
  const auto blocked = depth.WaitFor([&](const ralc_msgs::DepthScan& s) { return std::abs(middle(s) - 1.0f) < 0.1f; });
  EXPECT_NEAR(middle(blocked), 1.0, 0.1);
  o.action(ralc_msgs::OBSTACLE_REMOVE);
  ASSERT_TRUE(obstacles.Write(o));
  depth.WaitFor([&](const ralc_msgs::DepthScan& s) { return !(middle(s) < 1.5f); });

  sim.Signal(SIGTERM);
  const auto status = sim.Wait(20.0);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(status->success()) << status->ToString();
}

}  // namespace
}  // namespace ralc
