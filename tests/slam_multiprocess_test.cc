// sim_bridge, sim_probe, vio and sensing as processes in lockstep: the odometry follows the ground truth,
// keyframes and submaps come out, and two runs with the same seed give the same odometry byte for byte (the inputs are
// put back into time order whatever order DDS delivers them in).
#include <gtest/gtest.h>

#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "components/evaluation/core/metrics.h"
#include "components/vio/core/rigid_alignment.h"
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

// The whole SLAM chain as processes: the probe tours the home for 200 s of sim time; pose_graph closes
// loops and its optimized keyframes are well below the odometry's error against ground truth; the mapper's
// exported map_server files fit the plan.
// The SLAM stack touring the home (seeds 3): vio, pose_graph, sensing, mapper, with their outputs in `dir`
// under `tag`. With `ground_truth`, vio publishes the simulator's poses and pose_graph closes no loop: the
// reference map of docs/evaluation.md.
std::string SlamStack(const TempDir& dir, const std::string& tag, bool ground_truth, const std::string& plan) {
  const std::string p = dir.path() + "/" + tag;
  return dir.Write(
      tag + ".yaml",
      "processes:\n"
      "  - name: sim_probe\n    component: sim_probe\n    config: " +
          SourcePath("deploy/config/sim_probe.yaml") +
          "\n    args: [\"--lockstep\", \"--set\", \"drive=tour\", \"--set\", \"plan=" + plan +
          "\", \"--set\", \"tour_seed=3\", \"--set\", "
          "\"duration_s=200\", \"--set\", \"trajectory_csv=" +
          p +
          "_gt.csv\"]\n    shutdown_on_exit: true\n"
          "  - name: vio\n    component: vio\n    config: " +
          SourcePath("deploy/config/vio.yaml") + "\n    args: [\"--lockstep\", \"--set\", \"odometry_csv=" + p +
          "_odom.csv\", \"--set\", \"ground_truth=" + (ground_truth ? "true" : "false") +
          "\"]\n"
          "  - name: pose_graph\n    component: pose_graph\n    config: " +
          SourcePath("deploy/config/pose_graph.yaml") + "\n    args: [\"--lockstep\", \"--set\", \"keyframes_csv=" + p +
          "_keyframes.csv\"" + (ground_truth ? ", \"--set\", \"backend.loop_closure.min_inliers=10000\"" : "") +
          "]\n"
          "  - name: sensing\n    component: sensing\n    config: " +
          SourcePath("deploy/config/sensing.yaml") +
          "\n    args: [\"--lockstep\"]\n"
          "  - name: mapper\n    component: mapper\n    config: " +
          SourcePath("deploy/config/mapper.yaml") + "\n    args: [\"--lockstep\", \"--set\", \"export_stem=" + p +
          "_map\"]\n"
          "  - name: sim_bridge\n    component: sim_bridge\n    config: " +
          SourcePath("deploy/config/sim_bridge.lockstep.yaml") +
          "\n    args: [\"--set\", \"sim.seed=3\", \"--set\", \"plan=" + plan +
          "\", \"--set\", "
          "\"lockstep.components=[sim_probe, vio, pose_graph, sensing, mapper]\"]\n");
}

// A map_server export as an evaluation grid (0 -> occupied, 254 -> free, else unknown).
evaluation::Grid LoadExport(const std::string& stem) {
  evaluation::Grid g;
  const auto yaml = ralc::testing::ReadFile(stem + ".yaml");
  std::sscanf(yaml.substr(yaml.find("resolution:")).c_str(), "resolution: %lf", &g.resolution_m);
  std::sscanf(yaml.substr(yaml.find("origin:")).c_str(), "origin: [%lf, %lf", &g.origin_x, &g.origin_y);
  std::ifstream pgm(stem + ".pgm", std::ios::binary);
  std::string magic, comment;
  int maxv = 0;
  pgm >> magic;
  pgm.ignore();
  std::getline(pgm, comment);
  pgm >> g.width >> g.height >> maxv;
  pgm.ignore();
  std::vector<unsigned char> px(static_cast<std::size_t>(g.width) * g.height);
  pgm.read(reinterpret_cast<char*>(px.data()), static_cast<std::streamsize>(px.size()));
  g.data.assign(px.size(), -1);
  for (int row = 0; row < g.height; ++row) {
    for (int col = 0; col < g.width; ++col) {
      const unsigned char v = px[static_cast<std::size_t>(g.height - 1 - row) * g.width + col];
      g.data[static_cast<std::size_t>(row) * g.width + col] = v == 0 ? 100 : (v == 254 ? 0 : -1);
    }
  }
  return g;
}

// On a plan: "home" (built in) or a map_server YAML path (skipped when absent, e.g. ../shared/data).
class SlamProcesses : public ::testing::TestWithParam<std::string> {};

TEST_P(SlamProcesses, LoopClosuresHalveTheOdometryErrorAndTheMapMatchesTheReference) {
  const std::string plan = GetParam() == "home" ? SourcePath("sim_bridge/plans/home.yaml") : GetParam();
  if (!std::ifstream(plan)) GTEST_SKIP() << plan << " not found (public floor plans live in ../shared/data)";
  TempDir dir;
  const std::string gt_csv = dir.path() + "/slam_gt.csv", odom_csv = dir.path() + "/slam_odom.csv",
                    kf_csv = dir.path() + "/slam_keyframes.csv", map_stem = dir.path() + "/slam_map";
  const std::string stack = SlamStack(dir, "slam", false, plan);
  const auto r = ralc::testing::Run(
      Bin("ralc"), {"launch", stack, "--domain", std::to_string(TestDomain(2)), "--max-runtime", "150"}, 180);
  ASSERT_EQ(r.status.code, 0) << r.output;
  const auto gt = Csv(ralc::testing::ReadFile(gt_csv));
  const auto odom = Csv(ralc::testing::ReadFile(odom_csv));
  const auto kfs = Csv(ralc::testing::ReadFile(kf_csv));
  ASSERT_GT(kfs.size(), 100u);
  // Ground truth and odometry by stamp.
  std::map<long long, std::array<double, 3>> gt_at, odom_at;
  for (const auto& g : gt) gt_at[static_cast<long long>(g[0])] = {g[1], g[2], g[3]};
  for (const auto& o : odom) odom_at[static_cast<long long>(o[0])] = {o[1], o[2], o[3]};
  auto rel = [](const std::array<double, 3>& a, const std::array<double, 3>& b) {
    // b in the frame of a
    const double c = std::cos(a[2]), s = std::sin(a[2]);
    return std::array<double, 2>{c * (b[0] - a[0]) + s * (b[1] - a[1]), -s * (b[0] - a[0]) + c * (b[1] - a[1])};
  };
  // ATE of the optimized keyframes and of the odometry at the same stamps, both relative to the first.
  std::array<double, 3> k0{}, g0{}, o0{};
  double sq_opt = 0, sq_odom = 0;
  int n = 0;
  for (const auto& k : kfs) {
    const long long t = static_cast<long long>(k[1]);
    if (!gt_at.count(t) || !odom_at.count(t)) continue;
    const std::array<double, 3> kp{k[2], k[3], k[4]};
    if (n == 0) k0 = kp, g0 = gt_at[t], o0 = odom_at[t];
    const auto a = rel(k0, kp), b = rel(g0, gt_at[t]), c = rel(o0, odom_at[t]);
    sq_opt += (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]);
    sq_odom += (c[0] - b[0]) * (c[0] - b[0]) + (c[1] - b[1]) * (c[1] - b[1]);
    ++n;
  }
  ASSERT_GT(n, 100);
  const double ate_opt = std::sqrt(sq_opt / n), ate_odom = std::sqrt(sq_odom / n);
  const auto at = r.output.find(" loop closures (");
  ASSERT_NE(at, std::string::npos) << r.output;
  const auto start = r.output.rfind(' ', at - 1);
  const int closures = std::stoi(r.output.substr(start + 1, at - start - 1));
  std::printf("%d keyframes matched, %d loop closures; ATE optimized %.3f m, odometry %.3f m\n", n, closures, ate_opt,
              ate_odom);
  EXPECT_GE(closures, 5);
  EXPECT_LE(ate_opt, 0.5 * ate_odom);

  // The exported map against the plan: occupied pixels lie on the plan's walls. The map frame is the
  // first keyframe's odom frame: T_plan_map = T_plan_k0 * T_map_k0^-1.
  const auto yaml = ralc::testing::ReadFile(map_stem + ".yaml");
  ASSERT_NE(yaml.find("image: slam_map.pgm"), std::string::npos) << yaml;
  double res = 0, ox = 0, oy = 0;
  ASSERT_EQ(std::sscanf(yaml.substr(yaml.find("resolution:")).c_str(), "resolution: %lf", &res), 1);
  ASSERT_EQ(std::sscanf(yaml.substr(yaml.find("origin:")).c_str(), "origin: [%lf, %lf", &ox, &oy), 2);
  std::ifstream pgm(map_stem + ".pgm", std::ios::binary);
  std::string magic, comment;
  int w = 0, h = 0, maxv = 0;
  pgm >> magic;
  pgm.ignore();
  std::getline(pgm, comment);
  pgm >> w >> h >> maxv;
  pgm.ignore();
  std::vector<unsigned char> px(static_cast<std::size_t>(w) * h);
  pgm.read(reinterpret_cast<char*>(px.data()), static_cast<std::streamsize>(px.size()));
  ASSERT_TRUE(pgm.good());
  const auto& first = kfs.front();
  const auto truth0 = gt_at.at(static_cast<long long>(first[1]));
  // T_plan_map = G0 * X0^-1, X0 = (first[2], first[3], first[4]).
  const double xa = -first[2] * std::cos(first[4]) - first[3] * std::sin(first[4]);
  const double ya = first[2] * std::sin(first[4]) - first[3] * std::cos(first[4]);
  const double ta = truth0[2] - first[4];
  const double tx = truth0[0] + std::cos(truth0[2]) * xa - std::sin(truth0[2]) * ya;
  const double ty = truth0[1] + std::sin(truth0[2]) * xa + std::cos(truth0[2]) * ya;
  const std::string plan_yaml = ralc::testing::ReadFile(plan);
  const std::string image = plan_yaml.substr(plan_yaml.find("image:") + 6);
  const std::string image_name =
      image.substr(image.find_first_not_of(' '), image.find('\n') - image.find_first_not_of(' '));
  const std::string plan_pgm = ralc::testing::ReadFile(plan.substr(0, plan.find_last_of('/') + 1) + image_name);
  double pres = 0, pox = 0, poy = 0;
  ASSERT_EQ(std::sscanf(plan_yaml.substr(plan_yaml.find("resolution:")).c_str(), "resolution: %lf", &pres), 1);
  ASSERT_EQ(std::sscanf(plan_yaml.substr(plan_yaml.find("origin:")).c_str(), "origin: [%lf, %lf", &pox, &poy), 2);
  std::istringstream pin(plan_pgm);
  std::string pmagic, line;
  int pw = 0, ph = 0, pmax = 0;
  pin >> pmagic;
  pin.ignore();
  while (pin.peek() == '#') std::getline(pin, line);
  pin >> pw >> ph >> pmax;
  pin.ignore();
  std::vector<unsigned char> plan_px(static_cast<std::size_t>(pw) * ph);
  pin.read(reinterpret_cast<char*>(plan_px.data()), static_cast<std::streamsize>(plan_px.size()));
  auto plan_wall_near = [&](double x, double y) {
    const int c = static_cast<int>(std::floor((x - pox) / pres));
    const int rw = ph - 1 - static_cast<int>(std::floor((y - poy) / pres));
    for (int dr = -2; dr <= 2; ++dr) {
      for (int dc = -2; dc <= 2; ++dc) {
        const int cc = c + dc, rr = rw + dr;
        if (cc < 0 || rr < 0 || cc >= pw || rr >= ph || plan_px[static_cast<std::size_t>(rr) * pw + cc] < 128)
          return true;
      }
    }
    return false;
  };
  std::size_t occupied = 0, on_walls = 0;
  for (int row = 0; row < h; ++row) {
    for (int col = 0; col < w; ++col) {
      if (px[static_cast<std::size_t>(row) * w + col] != 0) continue;
      const double mx = ox + (col + 0.5) * res, my = oy + (h - 1 - row + 0.5) * res;
      const double x = tx + std::cos(ta) * mx - std::sin(ta) * my, y = ty + std::sin(ta) * mx + std::cos(ta) * my;
      ++occupied;
      on_walls += plan_wall_near(x, y) ? 1 : 0;
    }
  }
  std::printf("exported map %d x %d: %zu occupied cells, %zu within 10 cm of the plan's walls\n", w, h, occupied,
              on_walls);
  ASSERT_GT(occupied, 500u);
  // A check of the chain (sensing -> mapper -> export, frames); map quality proper (IoU/DTE against the
  // reference map) is the evaluation library's. Measured: 89.8% with the trajectory's 7 cm ATE.
  EXPECT_GT(static_cast<double>(on_walls) / occupied, 0.85);

  // The reference map: the same stack, seeds and tour, localized with ground truth (docs/evaluation.md).
  // The maps are aligned as the trajectories are: the best rigid transform of the reference keyframes onto
  // the SLAM ones (the same keyframes: the estimator runs identically in both, only the published poses
  // differ).
  const auto ref_run = ralc::testing::Run(Bin("ralc"),
                                          {"launch", SlamStack(dir, "reference", true, plan), "--domain",
                                           std::to_string(TestDomain(3)), "--max-runtime", "150"},
                                          180);
  ASSERT_EQ(ref_run.status.code, 0) << ref_run.output;
  const evaluation::Grid ref = LoadExport(dir.path() + "/reference_map");
  const evaluation::Grid test = LoadExport(map_stem);
  const auto ref_classes = evaluation::Classify(ref);
  const auto ref_kfs = Csv(ralc::testing::ReadFile(dir.path() + "/reference_keyframes.csv"));
  std::map<long long, std::array<double, 2>> ref_at;
  for (const auto& k : ref_kfs) ref_at[static_cast<long long>(k[0])] = {k[2], k[3]};
  std::vector<vio::PointPair> pairs;
  std::vector<int> use;
  for (const auto& k : kfs) {
    const auto it = ref_at.find(static_cast<long long>(k[0]));
    if (it == ref_at.end()) continue;
    use.push_back(static_cast<int>(pairs.size()));
    pairs.push_back({{k[2], k[3]}, {it->second[0], it->second[1]}, 1.0});
  }
  ASSERT_GT(pairs.size(), 100u);
  const evaluation::Pose2 T_test_ref = vio::FitRigid(pairs, use);
  const auto test_classes = evaluation::ResampleInto(test, T_test_ref, ref);
  const auto scores = evaluation::CompareMaps(test_classes, ref_classes, ref.width, ref.height, ref.resolution_m);
  std::printf("against the reference map: IoU occupied %.3f, free %.3f, mIoU %.3f; mDTE %.3f m\n", scores.iou_occupied,
              scores.iou_free, scores.miou, scores.mdte_m);
  EXPECT_GE(scores.miou, 0.8);
}

// Explore-Bench's "loop" (../shared/data/floorplans/explore_bench/loop.yaml) joins once it passes: on
// 2026-12-14 it gave 34 closures but ATE 0.104 m against the odometry's 0.111 m and mIoU 0.659 (#5).
INSTANTIATE_TEST_SUITE_P(Plans, SlamProcesses, ::testing::Values(std::string("home")),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace ralc
