// The paper's recovery scenario (issue #8, "Exploration Recovery"), in the simulator: R-ALC on a
// multi-room plan; during region 2 clutter is put round the robot at run time, so that it cannot reach
// places it has been to; the failure is detected, the robot is returned to the dock and the clutter
// removed; the checkpoint of the last completed region is restored; exploration completes. Against an
// undisturbed run of the same seed: the same coverage (within 0.02), and the completed regions are not
// explored again (the time from the restore to the next region's discovery is reported). Every component
// its own process, in lockstep; the test drives the clutter over DDS on the run's domain.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <thread>

#include "components/checkpointer/core/checkpoint_file.h"
#include "components/common/core/topics.h"
#include "components/common/dds/pubsub.h"
#include "components/evaluation/core/run.h"
#include "tests/support/harness.h"
#include "tests/support/latest.h"

namespace ralc {
namespace {

using namespace std::chrono_literals;
using ralc::testing::Bin;
using ralc::testing::TempDir;
using ralc::testing::TestDomain;

using ralc::testing::Latest;

// The plan: the built-in two_rooms with small regions (1.5 x 1.5 up to 2.5 x 2.5 m, so that the small plan
// holds several), or $RALC_RECOVERY_PLAN (a built-in name or a map_server .yaml) with the default regions.
std::string Plan() {
  const char* p = std::getenv("RALC_RECOVERY_PLAN");
  return p != nullptr && *p != '\0' ? p : "two_rooms";
}
bool SmallPlan() { return Plan() == "two_rooms"; }
double WallLimit() { return (SmallPlan() ? 400 : 2400) * ralc::testing::TimeScale(); }

std::vector<std::string> RegionSets() {
  return SmallPlan() ? ralc::testing::SmallRegionArgs() : std::vector<std::string>{};
}

std::vector<std::string> ExploreArgs(const std::string& out, int domain) {
  std::vector<std::string> args = {
      "explore", "--plan", Plan(), "--method", "ralc", "--seed", "1", "--out", out, "--domain", std::to_string(domain)};
  if (SmallPlan()) args.insert(args.end(), {"--timeout", "900"});
  const auto sets = RegionSets();
  args.insert(args.end(), sets.begin(), sets.end());
  return args;
}

nlohmann::json ReadJson(const std::string& path) {
  if (!std::filesystem::exists(path)) return nlohmann::json::object();
  return nlohmann::json::parse(ralc::testing::ReadFile(path));
}

TEST(RecoveryScenario, ClutterDuringRegion2IsRecoveredFromTheCheckpoint) {
  TempDir dir;
  const auto shm_before = ralc::testing::ShmFiles();
  // The undisturbed run.
  std::printf("[ recovery ] plan %s\n", Plan().c_str());
  const auto calm_run = ralc::testing::Run(Bin("ralc"), ExploreArgs(dir.path() + "/calm", TestDomain(0)), WallLimit());
  ASSERT_EQ(calm_run.status.code, 0) << calm_run.output;
  const auto calm = ReadJson(dir.path() + "/calm/metrics.json");
  EXPECT_EQ(ReadJson(dir.path() + "/calm/explorer.json")["recoveries"].get<int>(), 0) << "a recovery without a failure";

  // The disturbed one, its output into a file (nobody reads the pipe while the test waits on DDS).
  const int domain = TestDomain(1);
  const std::string out = dir.path() + "/disturbed";
  std::string command = "exec " + Bin("ralc");
  for (const auto& a : ExploreArgs(out, domain)) command += " '" + a + "'";
  command += " > '" + dir.path() + "/disturbed.log' 2>&1";
  launch::ChildProcess explore({"/bin/sh", {"-c", command}, {}});
  std::optional<launch::ExitStatus> status;
  {  // the test's own participant, gone before the shared-memory check at the end
    dds::Participant p(dds::ParticipantOptions{"recovery_test", domain, dds::ResolveProfileFile("")});
    Latest<ralc_msgs::ExplorationState> state;
    Latest<ralc_msgs::PoseStamped2D> truth;
    dds::Subscriber<ralc_msgs::ExplorationState> state_sub(p, common::topics::kExplorationState,
                                                           [&](const ralc_msgs::ExplorationState& m) { state.Set(m); });
    dds::Subscriber<ralc_msgs::PoseStamped2D> truth_sub(p, common::topics::kGroundTruth,
                                                        [&](const ralc_msgs::PoseStamped2D& m) { truth.Set(m); });
    dds::Publisher<ralc_msgs::SimObstacle> obstacles(p, common::topics::kObstacles);

    // Region 2 in discovery, the robot out of the dock's room (more than 2 m from where it started):
    // clutter all round it (four boxes 0.6 m away, closed at the corners), so that the dock cannot be
    // reached either. Not nearer: the camera looks forwards, and the navigator's back-ups (0.15 m each,
    // checked against the map only) once ran into a box put 0.23 m behind the robot (HouseExpo plan).
    const auto start = truth.Await([](const ralc_msgs::PoseStamped2D&) { return true; }, 60s);
    ASSERT_TRUE(start);
    std::uint32_t opened_at = 0;
    std::optional<ralc_msgs::PoseStamped2D> at;
    const auto in_region2 = state.Await(
        [&](const ralc_msgs::ExplorationState& s) {
          if (s.active_region_id() < 2 || s.phase() != ralc_msgs::EXPLORATION_REGION_DISCOVERY) return false;
          if (opened_at == 0) opened_at = s.cycle();
          std::lock_guard<std::mutex> l(truth.m);
          at = truth.value;
          return at && std::hypot(at->pose().x() - start->pose().x(), at->pose().y() - start->pose().y()) > 2.0;
        },
        std::chrono::seconds(static_cast<int>(WallLimit())));
    ASSERT_TRUE(in_region2 && at) << ralc::testing::ReadFile(dir.path() + "/disturbed.log");
    ASSERT_TRUE(obstacles.WaitForMatched(1, 20s));
    const double x = at->pose().x(), y = at->pose().y();
    struct Box {
      double dx, dy, hw, hh;
    };
    const Box ring[] = {{0.6, 0, 0.05, 0.65}, {-0.6, 0, 0.05, 0.65}, {0, 0.6, 0.65, 0.05}, {0, -0.6, 0.65, 0.05}};
    std::uint32_t id = 1;
    for (const Box& b : ring) {
      ralc_msgs::SimObstacle o;
      o.action(ralc_msgs::OBSTACLE_ADD);
      o.id(id++);
      o.pose().x(x + b.dx);
      o.pose().y(y + b.dy);
      o.half_width_m(b.hw);
      o.half_height_m(b.hh);
      ASSERT_TRUE(obstacles.Write(o));
    }
    const std::uint32_t cluttered_at = state.value->cycle();
    std::printf("[ recovery ] clutter round (%.2f, %.2f) at cycle %u, in region %u (opened at cycle %u)\n", x, y,
                cluttered_at, in_region2->active_region_id(), opened_at);

    // The failure detected: the robot goes (or is taken) back; the clutter is removed, as in the paper.
    const auto recovering = state.Await(
        [](const ralc_msgs::ExplorationState& s) {
          return s.phase() == ralc_msgs::EXPLORATION_RECOVERY || s.phase() == ralc_msgs::EXPLORATION_FAILED ||
                 s.phase() == ralc_msgs::EXPLORATION_FINISHED;
        },
        std::chrono::seconds(static_cast<int>(WallLimit())));
    ASSERT_TRUE(recovering) << ralc::testing::ReadFile(dir.path() + "/disturbed.log");
    EXPECT_EQ(recovering->phase(), ralc_msgs::EXPLORATION_RECOVERY) << recovering->phase();
    const std::uint32_t detected_at = recovering->cycle();
    ralc_msgs::SimObstacle clear;
    clear.action(ralc_msgs::OBSTACLE_CLEAR);
    ASSERT_TRUE(obstacles.Write(clear));
    std::printf("[ recovery ] failure detected at cycle %u (%u cycles after the clutter); clutter removed\n",
                detected_at, detected_at - cluttered_at);

    status = explore.Wait(WallLimit() * 1.5);
  }
  ASSERT_TRUE(status) << "the exploration did not end";
  const std::string log = ralc::testing::ReadFile(dir.path() + "/disturbed.log");
  EXPECT_TRUE(status->success()) << status->ToString() << "\n" << log;
  // The story: the explorer's transitions, the checkpointer, the restores.
  for (const auto& line : ralc::testing::Lines(ralc::testing::ReadFile(out + "/explore.log"))) {
    if ((line.find("[explorer]") != std::string::npos && line.find("->") != std::string::npos) ||
        line.find("recovery") != std::string::npos || line.find("restore") != std::string::npos ||
        line.find("joins the graph") != std::string::npos || line.find("teleport") != std::string::npos ||
        line.find("] collision ") != std::string::npos) {
      std::printf("%s\n", line.c_str());
    }
  }
  const auto disturbed = ReadJson(out + "/metrics.json");
  const auto report = ReadJson(out + "/explorer.json");
  ASSERT_TRUE(disturbed.contains("coverage") && calm.contains("coverage")) << log;
  EXPECT_TRUE(disturbed["finished"].get<bool>()) << disturbed.dump(1);
  EXPECT_EQ(report["recoveries"].get<int>(), 1) << report.dump(1);
  // The same coverage as the undisturbed run.
  EXPECT_GE(disturbed["coverage"].get<double>(), calm["coverage"].get<double>() - 0.02);
  EXPECT_EQ(disturbed["collisions"].get<double>(), 0);

  // The restore, and what came after it, from the run's log.
  const std::string explorer_log = ralc::testing::ReadFile(out + "/explore.log");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(
      explorer_log, m, std::regex(R"(cycle (\d+): -> exploring: restored from the checkpoint after region (\d+))")))
      << explorer_log.substr(explorer_log.size() > 4000 ? explorer_log.size() - 4000 : 0);
  const int restored_at = std::stoi(m[1]);
  const int region = std::stoi(m[2]);
  EXPECT_GE(region, 1);
  // The next region's discovery after the restore: the completed ones are not explored again.
  const std::string after = m.suffix();
  std::smatch next;
  ASSERT_TRUE(std::regex_search(after, next, std::regex(R"(\[region_manager\].*cycle (\d+): region (\d+) opened)")));
  const int reopened_at = std::stoi(next[1]);
  EXPECT_EQ(std::stoi(next[2]), region + 1) << "the region after the checkpoint's, not an earlier one";
  EXPECT_LT(reopened_at - restored_at, 60) << "cycles from the restore to the next region";
  std::printf(
      "[ recovery ] restored region %d's checkpoint at cycle %d; region %d opened %d cycles later (the turn at the "
      "dock and the way to it: no completed region explored again); %s\n"
      "[ recovery ] undisturbed: %.0f s, coverage %.3f, mIoU %.3f; disturbed: %.0f s, coverage %.3f, mIoU %.3f\n",
      region, restored_at, region + 1, reopened_at - restored_at,
      std::regex_search(explorer_log, std::regex("returned to the dock by the simulator's teleport"))
          ? "the dock was unreachable: returned by teleport"
          : "driven back to the dock",
      calm["duration_s"].get<double>(), calm["coverage"].get<double>(), calm["miou"].get<double>(),
      disturbed["duration_s"].get<double>(), disturbed["coverage"].get<double>(), disturbed["miou"].get<double>());

  // Checkpoints: every one verifies; those written after the restore continue the sequence.
  const checkpointer::CheckpointDir store(out + "/checkpoints");
  const auto v = store.Verify();
  EXPECT_TRUE(v.bad.empty()) << (v.bad.empty() ? "" : v.bad[0].what());
  // One for each region this run completed (not the undisturbed run's count: after the restore the next
  // region opens where the robot then is, and the plan may be covered by one region fewer or more).
  EXPECT_GE(v.good.size(), disturbed["regions_completed"].get<std::size_t>());
  ASSERT_FALSE(v.good.empty());
  EXPECT_GT(v.good.front().header.region_id(), static_cast<std::uint32_t>(region))
      << "no checkpoint after the restored one's region";
  std::uint64_t restored_sequence = 0;  // the restored checkpoint's (the first for its region)
  for (const auto& c : v.good) {
    if (c.header.region_id() == static_cast<std::uint32_t>(region)) restored_sequence = c.header.sequence();
  }
  EXPECT_GT(v.good.front().header.sequence(), restored_sequence) << "the sequence goes on after the restore";
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, TestDomain(0)), std::vector<std::string>{});
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, TestDomain(1)), std::vector<std::string>{});
}

// `ralc explore --resume DIR` (issue #8): a run stopped part way (every process ended at its sim-time
// limit) goes on from its newest checkpoint in a new stack: its method and plan, the completed regions
// kept, the next region opened after the checkpoint's, the exploration finished.
TEST(RecoveryScenario, AStoppedRunResumesFromItsNewestCheckpoint) {
  TempDir dir;
  const auto shm_before = ralc::testing::ShmFiles();
  const std::string out = dir.path() + "/run";
  auto first_args = ExploreArgs(out, TestDomain(2));
  // Stopped part way: after a minute of sim time on two_rooms (two regions done), ten on another plan.
  const std::string stop_at = SmallPlan() ? "60" : "600";
  bool has_timeout = false;
  for (std::size_t i = 0; i < first_args.size(); ++i) {
    if (first_args[i] == "--timeout") first_args[i + 1] = stop_at, has_timeout = true;
  }
  if (!has_timeout) first_args.insert(first_args.end(), {"--timeout", stop_at});
  const auto first = ralc::testing::Run(Bin("ralc"), first_args, WallLimit());
  EXPECT_EQ(first.status.code, 1) << "stopped by its time limit, not finished:\n" << first.output;
  const auto stopped = checkpointer::CheckpointDir(out + "/checkpoints").LoadLatest();
  ASSERT_TRUE(stopped) << first.output;
  const std::uint32_t region = stopped->header.region_id();

  std::vector<std::string> args = {"explore", "--resume", out, "--domain", std::to_string(TestDomain(3))};
  const auto sets = RegionSets();
  args.insert(args.end(), sets.begin(), sets.end());
  const auto resumed = ralc::testing::Run(Bin("ralc"), args, WallLimit());
  std::printf("%s", resumed.output.substr(resumed.output.size() > 1200 ? resumed.output.size() - 1200 : 0).c_str());
  EXPECT_EQ(resumed.status.code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resuming " + out), std::string::npos) << resumed.output;
  const auto metrics = ReadJson(out + "/metrics.json");
  ASSERT_TRUE(metrics.contains("coverage")) << resumed.output;
  EXPECT_TRUE(metrics["finished"].get<bool>());
  EXPECT_GE(metrics["coverage"].get<double>(), 0.95);
  EXPECT_EQ(metrics["method"], "ralc");
  // One clock over both parts: the resumed run's goes on from the first one's end, and the first part's
  // ground truth is kept, so that a closure to a restored keyframe is judged against where it was.
  const auto truth = evaluation::ReadTrajectoryCsv(out + "/ground_truth.csv");
  ASSERT_FALSE(truth.empty());
  EXPECT_LT(common::NsToSeconds(truth.front().stamp_ns), 1.0);
  for (std::size_t i = 1; i < truth.size(); ++i) {
    ASSERT_LT(truth[i - 1].stamp_ns, truth[i].stamp_ns) << "ground truth " << i << " of " << truth.size();
  }
  EXPECT_GT(metrics["duration_s"].get<double>(), std::stod(stop_at)) << "the first part's time counts";
  EXPECT_EQ(metrics["false_closures"].get<double>(), 0) << metrics.dump(1);
  const std::string log = ralc::testing::ReadFile(out + "/explore.log");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(log, m, std::regex(R"(-> exploring: restored from the checkpoint after region (\d+))")))
      << log.substr(log.size() > 3000 ? log.size() - 3000 : 0);
  EXPECT_EQ(static_cast<std::uint32_t>(std::stoi(m[1])), region);
  std::smatch next;
  const std::string after = m.suffix();
  ASSERT_TRUE(std::regex_search(after, next, std::regex(R"(\[region_manager\].*region (\d+) opened)")));
  EXPECT_EQ(static_cast<std::uint32_t>(std::stoi(next[1])), region + 1);
  // The checkpoints of the resumed run continue the sequence of the first one's.
  const auto v = checkpointer::CheckpointDir(out + "/checkpoints").Verify();
  EXPECT_TRUE(v.bad.empty());
  ASSERT_FALSE(v.good.empty());
  EXPECT_GE(v.good.front().header.sequence(), stopped->header.sequence());
  std::printf(
      "[ resume ] stopped at %s s after region %u; resumed: %.0f s of sim time in all, coverage %.3f, mIoU %.3f, %zu "
      "checkpoints\n",
      stop_at.c_str(), region, metrics["duration_s"].get<double>(), metrics["coverage"].get<double>(),
      metrics["miou"].get<double>(), v.good.size());
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, TestDomain(2)), std::vector<std::string>{});
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, TestDomain(3)), std::vector<std::string>{});
}

}  // namespace
}  // namespace ralc
