// sim_bridge, sim_probe, vio and sensing as processes in lockstep: the odometry follows the ground truth,
// keyframes and submaps come out, and two runs with the same seed give the same odometry byte for byte (the inputs are
// put back into time order whatever order DDS delivers them in).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/support/harness.h"

namespace ralc {
namespace {

using ralc::testing::Bin;
using ralc::testing::SourcePath;
using ralc::testing::TempDir;
using ralc::testing::TestDomain;

std::vector<std::vector<double>> Csv(const std::string& text) {
  std::vector<std::vector<double>> rows;
  const auto lines = ralc::testing::Lines(text);
  for (std::size_t k = 1; k < lines.size(); ++k) {
    std::vector<double> row;
    std::stringstream ss(lines[k]);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

std::string Stack(const TempDir& dir, int run, const std::string& odom_csv, const std::string& gt_csv) {
  return dir.Write(
      "stack_" + std::to_string(run) + ".yaml",
      "processes:\n"
      "  - name: sim_probe\n    component: sim_probe\n    config: " +
          SourcePath("deploy/config/sim_probe.yaml") +
          "\n    args: [\"--lockstep\", \"--set\", \"duration_s=20\", \"--set\", \"trajectory_csv=" + gt_csv +
          "\"]\n    shutdown_on_exit: true\n"
          "  - name: vio\n    component: vio\n    config: " +
          SourcePath("deploy/config/vio.yaml") + "\n    args: [\"--lockstep\", \"--set\", \"odometry_csv=" + odom_csv +
          "\"]\n"
          "  - name: sensing\n    component: sensing\n    config: " +
          SourcePath("deploy/config/sensing.yaml") +
          "\n    args: [\"--lockstep\"]\n"
          "  - name: sim_bridge\n    component: sim_bridge\n    config: " +
          SourcePath("deploy/config/sim_bridge.lockstep.yaml") +
          "\n    args: [\"--set\", \"sim.seed=11\", \"--set\", \"lockstep.components=[sim_probe, vio, sensing]\"]\n");
}

TEST(SlamFrontEnd, OdometryFollowsTheGroundTruthIsReproducibleAndSubmapsComeOut) {
  TempDir dir;
  const auto shm_before = ralc::testing::ShmFiles();
  std::vector<std::string> odometry;
  std::string gt_text, output;
  for (int run = 0; run < 2; ++run) {
    const std::string odom_csv = dir.path() + "/odom_" + std::to_string(run) + ".csv";
    const std::string gt_csv = dir.path() + "/gt_" + std::to_string(run) + ".csv";
    const auto r = ralc::testing::Run(Bin("ralc"),
                                      {"launch", Stack(dir, run, odom_csv, gt_csv), "--domain",
                                       std::to_string(TestDomain(run)), "--max-runtime", "90"},
                                      120);
    ASSERT_EQ(r.status.code, 0) << r.output;
    odometry.push_back(ralc::testing::ReadFile(odom_csv));
    if (run == 0) {
      gt_text = ralc::testing::ReadFile(gt_csv);
      output = r.output;
    }
  }
  // The run is [0, 20 s]: what the processes do while they wind down (the simulator may run a tick more
  // before its stop) is not part of it; 19.5 s leaves the inputs the sequencer still holds at the end.
  auto within = [](const std::string& text) {
    std::string out;
    for (const auto& line : ralc::testing::Lines(text)) {
      if (!line.empty() && std::isdigit(static_cast<unsigned char>(line[0])) && std::stoll(line) > 19'500'000'000LL) {
        continue;
      }
      out += line + "\n";
    }
    return out;
  };
  EXPECT_TRUE(within(odometry[0]) == within(odometry[1])) << "two lockstep runs with seed 11 give different odometry";
  const auto odom = Csv(within(odometry[0]));
  const auto gt = Csv(gt_text);
  // 19.5 s of odometry and 20 s of ground truth at 50 Hz.
  ASSERT_GE(odom.size(), 970u);  // to 19.5 s
  ASSERT_GE(gt.size(), 990u);
  // Odometry starts at the origin of the odom frame, where the ground truth starts: compare the motion.
  const double x0 = gt[0][1], y0 = gt[0][2], a0 = gt[0][3];
  double distance = 0;
  for (std::size_t k = 1; k < gt.size(); ++k) distance += std::hypot(gt[k][1] - gt[k - 1][1], gt[k][2] - gt[k - 1][2]);
  const auto& last = odom.back();
  const double ex = x0 + std::cos(a0) * last[1] - std::sin(a0) * last[2];
  const double ey = y0 + std::sin(a0) * last[1] + std::cos(a0) * last[2];
  // The ground truth sample at the odometry's last stamp.
  const auto at = std::min_element(gt.begin(), gt.end(), [&](const auto& a, const auto& b) {
    return std::abs(a[0] - last[0]) < std::abs(b[0] - last[0]);
  });
  const double error = std::hypot(ex - (*at)[1], ey - (*at)[2]);
  std::printf("travelled %.2f m, odometry error at the end %.3f m (%.2f%%)\n", distance, error, 100 * error / distance);
  EXPECT_GT(distance, 4.0);
  EXPECT_LT(error, 0.05 * distance);
  // Keyframes were published: the vio log names how many.
  EXPECT_NE(output.find(" keyframes"), std::string::npos) << output;
  EXPECT_EQ(output.find(" 0 keyframes"), std::string::npos) << output;
  // And submaps: "N submaps from M scans" with N >= 2.
  const auto at_submaps = output.find(" submaps from ");
  ASSERT_NE(at_submaps, std::string::npos) << output;
  const auto start = output.rfind(' ', at_submaps - 1);
  EXPECT_GE(std::stoi(output.substr(start + 1, at_submaps - start - 1)), 2) << output.substr(start, 80);
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, TestDomain(0)), std::vector<std::string>{});
}

// A scenario of the SLAM chain as processes: the probe drives `plan` (a tour from `tour_seed`, or laps of
// `route` when given) for `duration_s` of sim time.
struct Scenario {
  std::string name;
  std::string plan;   // a map_server YAML, relative to the source tree
  std::string route;  // sim_probe's route, "[x0, y0, x1, y1, ...]" ("": the seeded tour)
  double duration_s = 200;
  int min_closures = 5;
  std::vector<std::string> sim_sets;  // extra sim_bridge --set overrides
  // A gyro whose bias wanders ten times as fast as the default's (and vio told so): a 200 s tour with the
  // default gyro drifts about 3 cm, too little for loop closures to have anything to halve.
  bool poor_gyro = false;
};

constexpr const char* kPoorGyroWalk = "0.0004";
constexpr double kAteFloorM = 0.02;  // rad/s^2/sqrt(Hz), against the default 0.00004

// The SLAM stack (seeds 3) writing the run files of docs/evaluation.md into `dir`/`tag`. With
// `ground_truth`, vio publishes the simulator's poses and pose_graph closes no loop: the reference run.
std::string SlamStack(const TempDir& dir, const std::string& tag, bool ground_truth, const Scenario& sc,
                      const std::string& plan) {
  const std::string d = dir.path() + "/" + tag;
  std::filesystem::create_directories(d);
  auto set = [](const std::string& kv) { return ", \"--set\", \"" + kv + "\""; };
  const std::string drive = sc.route.empty() ? set("tour_seed=3") : set("route=" + sc.route);
  std::string extra, vio_extra;
  for (const auto& kv : sc.sim_sets) extra += set(kv);
  if (sc.poor_gyro) {
    extra += set(std::string("sim.imu.gyro_bias_random_walk=") + kPoorGyroWalk);
    vio_extra += set(std::string("estimator.gyro_bias_random_walk=") + kPoorGyroWalk);
  }
  return dir.Write(tag + ".yaml",
                   "processes:\n"
                   "  - name: sim_probe\n    component: sim_probe\n    config: " +
                       SourcePath("deploy/config/sim_probe.yaml") + "\n    args: [\"--lockstep\"" + set("drive=tour") +
                       set("plan=" + plan) + drive + set("duration_s=" + std::to_string(sc.duration_s)) +
                       set("trajectory_csv=" + d + "/ground_truth.csv") +
                       "]\n    shutdown_on_exit: true\n"
                       "  - name: vio\n    component: vio\n    config: " +
                       SourcePath("deploy/config/vio.yaml") + "\n    args: [\"--lockstep\"" +
                       set("odometry_csv=" + d + "/odometry.csv") +
                       set(std::string("ground_truth=") + (ground_truth ? "true" : "false")) + vio_extra +
                       "]\n"
                       "  - name: pose_graph\n    component: pose_graph\n    config: " +
                       SourcePath("deploy/config/pose_graph.yaml") + "\n    args: [\"--lockstep\"" +
                       set("keyframes_csv=" + d + "/keyframes.csv") + set("report_json=" + d + "/pose_graph.json") +
                       (ground_truth ? set("backend.loop_closure.min_inliers=10000") : "") +
                       "]\n"
                       "  - name: sensing\n    component: sensing\n    config: " +
                       SourcePath("deploy/config/sensing.yaml") + "\n    args: [\"--lockstep\"" +
                       set("report_json=" + d + "/sensing.json") +
                       "]\n"
                       "  - name: mapper\n    component: mapper\n    config: " +
                       SourcePath("deploy/config/mapper.yaml") + "\n    args: [\"--lockstep\"" +
                       set("export_stem=" + d + "/map") +
                       "]\n"
                       "  - name: sim_bridge\n    component: sim_bridge\n    config: " +
                       SourcePath("deploy/config/sim_bridge.lockstep.yaml") + "\n    args: [\"--set\", \"sim.seed=3\"" +
                       set("plan=" + plan) + set("lockstep.components=[sim_probe, vio, pose_graph, sensing, mapper]") +
                       extra + "]\n");
}

class SlamProcesses : public ::testing::TestWithParam<Scenario> {};

// Loop closures found and none false, the optimized keyframes at most half the odometry's error against
// ground truth (or within 2 cm of it), the exported map on the plan's walls and against the reference map (the same
// stack localized with ground truth) mIoU >= 0.8: scored by `ralc eval` (components/evaluation/core/run.h).
TEST_P(SlamProcesses, LoopClosuresHalveTheOdometryErrorAndTheMapMatchesTheReference) {
  const Scenario& sc = GetParam();
  const std::string plan = SourcePath(sc.plan);
  ASSERT_TRUE(std::ifstream(plan)) << plan << " not found";
  TempDir dir;
  const auto shm_before = ralc::testing::ShmFiles();
  // Both runs at once, on their own domains (the machine has two cores; each run is mostly one busy process
  // at a time in lockstep).
  auto launch = [&](const std::string& tag, bool ground_truth, int domain) {
    return ralc::testing::Run(
        Bin("ralc"),
        {"launch", SlamStack(dir, tag, ground_truth, sc, plan), "--domain", std::to_string(TestDomain(domain)),
         "--max-runtime", std::to_string(static_cast<int>(150 * ralc::testing::TimeScale()))},
        180);
  };
  auto reference = std::async(std::launch::async, [&] { return launch("reference", true, 3); });
  const auto r = launch("slam", false, 2);
  const auto ref_run = reference.get();
  ASSERT_EQ(r.status.code, 0) << r.output;
  ASSERT_EQ(ref_run.status.code, 0) << ref_run.output;

  const auto eval = ralc::testing::Run(
      Bin("ralc"), {"eval", dir.path() + "/slam", "--reference", dir.path() + "/reference", "--plan", plan}, 60);
  ASSERT_EQ(eval.status.code, 0) << eval.output;
  std::printf("%s", eval.output.c_str());
  const auto m = nlohmann::json::parse(ralc::testing::ReadFile(dir.path() + "/slam/metrics.json"));
  for (const char* key : {"loop_closures", "false_closures", "ate_m", "ate_odom_m", "submaps", "map_on_walls", "miou",
                          "mdte_m", "coverage"}) {
    ASSERT_TRUE(m.contains(key)) << key << " missing from metrics.json:\n" << m.dump(1);
  }
  EXPECT_GE(m["loop_closures"].get<double>(), sc.min_closures);
  EXPECT_EQ(m["false_closures"].get<double>(), 0);
  // Half the odometry's error, or 2 cm (the closures' own precision: a 200 s tour of the home with this
  // VIO leaves about 2.5 cm of drift, nothing for closures to halve).
  EXPECT_LE(m["ate_m"].get<double>(), std::max(0.5 * m["ate_odom_m"].get<double>(), kAteFloorM));
  EXPECT_GE(m["submaps"].get<double>(), 10);
  // A check of the chain's frames (sensing -> mapper -> export): occupied cells lie on the plan's walls.
  EXPECT_GT(m["map_on_walls"].get<double>(), 0.9);
  EXPECT_GE(m["miou"].get<double>(), 0.8);
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, TestDomain(2)), std::vector<std::string>{});
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, TestDomain(3)), std::vector<std::string>{});
}

INSTANTIATE_TEST_SUITE_P(
    Plans, SlamProcesses,
    ::testing::Values(
        // The built-in home, a seeded tour through its rooms for 200 s, with the poor gyro.
        Scenario{"home", "sim_bridge/plans/home.yaml", "", 200, 20, {}, true},
        // Explore-Bench's "loop" (25 x 25 m, a 3 m wide square corridor): one and a half laps in 400 s, the
        // big loop closed at the start and every keyframe of the second lap on the first.
        Scenario{"explore_bench_loop",
                 "tests/data/explore_bench/loop.yaml",
                 "[-8.5, 8.5, -8.5, -8.5, 8.5, -8.5, 8.5, 8.5]",
                 400,
                 100,
                 {}},
        // Robustness: 70% of the landmarks share 4 descriptors (descriptor matching alone would pair most
        // features wrongly); still no false closure accepted.
        Scenario{"home_repeated_descriptors",
                 "sim_bridge/plans/home.yaml",
                 "",
                 200,
                 10,
                 {"sim.features.repeated_fraction=0.7", "sim.features.repeated_descriptors=4"},
                 true}),
    [](const ::testing::TestParamInfo<Scenario>& p) { return p.param.name; });

}  // namespace
}  // namespace ralc
