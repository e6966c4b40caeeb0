// A run directory scored end to end: the files of docs/evaluation.md written by hand, with known answers.
#include "components/evaluation/core/run.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "components/common/core/errors.h"
#include "tests/support/harness.h"

namespace ralc::evaluation {
namespace {

using ralc::testing::TempDir;

// A 4 x 3 m room at 5 cm (walls on the border, a pillar inside) as map_server files `stem`.yaml/.pgm with
// its lower-left corner at (ox, oy).
void WriteRoom(const std::string& stem, double ox, double oy) {
  const int w = 80, h = 60;
  std::ofstream pgm(stem + ".pgm", std::ios::binary);
  pgm << "P5\n" << w << " " << h << "\n255\n";
  for (int row = 0; row < h; ++row) {  // top row first
    for (int col = 0; col < w; ++col) {
      const int r = h - 1 - row;
      const bool wall =
          r == 0 || r == h - 1 || col == 0 || col == w - 1 || (col >= 50 && col < 54 && r >= 30 && r < 34);
      pgm.put(static_cast<char>(wall ? 0 : 254));
    }
  }
  const std::string name = std::filesystem::path(stem).filename().string();
  std::ofstream(stem + ".yaml") << "image: " << name << ".pgm\nresolution: 0.05\norigin: [" << ox << ", " << oy
                                << ", 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
}

// A straight drive along y = 1.5 from x = 0.5 to 3.5 in plan coordinates; keyframes every 0.25 m expressed
// in a map frame whose origin is the first pose (so T_plan_map = (0.5, 1.5, 0)), shifted by `error_x`.
void WriteTrajectories(const std::string& dir, double error_x) {
  std::ofstream gt(dir + "/ground_truth.csv"), kf(dir + "/keyframes.csv"), odom(dir + "/odometry.csv");
  gt << "stamp_ns,x,y,yaw\n";
  kf << "id,stamp_ns,x,y,yaw\n";
  odom << "stamp_ns,x,y,yaw,var_x\n";
  for (int k = 0; k <= 12; ++k) {
    const long long t = 100000000LL * k;
    const double x = 0.5 + 0.25 * k;
    gt << t << "," << x << ",1.5,0\n";
    kf << k << "," << t << "," << x - 0.5 + error_x << ",0,0\n";
    odom << t << "," << (x - 0.5) * 1.02 << "," << 0.01 * k << ",0,1e-6\n";
  }
}

TEST(EvaluateRun, ScoresAPerfectRunAsPerfect) {
  TempDir dir;
  const std::string run = dir.path() + "/run", ref = dir.path() + "/ref";
  std::filesystem::create_directories(run);
  std::filesystem::create_directories(ref);
  WriteRoom(dir.path() + "/plan", 0.0, 0.0);
  // The map in the map frame: the plan moved by -T_plan_map.
  WriteRoom(run + "/map", -0.5, -1.5);
  WriteRoom(ref + "/map", -0.5, -1.5);
  WriteTrajectories(run, 0.0);
  WriteTrajectories(ref, 0.0);
  std::ofstream(run + "/pose_graph.json")
      << R"({"keyframes": 13, "candidates_tried": 5, "rejected": {"few_inliers": 2, "weak": 1},
             "optimizations": 2, "total_optimization_s": 0.004, "total_optimization_cpu_s": 0.003,
             "closures": [{"from": 0, "to": 12, "from_stamp_ns": 0, "to_stamp_ns": 1200000000,
                           "x": 3.0, "y": 0.01, "theta": 0.0},
                          {"from": 2, "to": 10, "from_stamp_ns": 200000000, "to_stamp_ns": 1000000000,
                           "x": 1.5, "y": 0.0, "theta": 0.0}]})";
  std::ofstream(run + "/sensing.json") << R"({"submaps": 3, "scans": 40})";
  EvaluateOptions o;
  o.reference_dir = ref;
  o.plan = dir.path() + "/plan.yaml";
  const Metrics m = EvaluateRun(run, o);
  EXPECT_NEAR(m.at("path_length_m"), 3.0, 1e-9);
  EXPECT_NEAR(m.at("duration_s"), 1.2, 1e-9);
  EXPECT_EQ(m.at("keyframes_final"), 13);
  EXPECT_NEAR(m.at("ate_m"), 0.0, 1e-9);
  EXPECT_GT(m.at("ate_odom_m"), 0.005);
  EXPECT_EQ(m.at("loop_closures"), 2);
  EXPECT_EQ(m.at("closures_judged"), 2);
  // The second closure measures 1.5 m where the truth is 2.0 m.
  EXPECT_EQ(m.at("false_closures"), 1);
  EXPECT_NEAR(m.at("max_closure_error_m"), 0.5, 1e-9);
  EXPECT_EQ(m.at("closures_rejected"), 3);
  EXPECT_NEAR(m.at("pgo_time_mean_ms"), 2.0, 1e-9);
  EXPECT_NEAR(m.at("pgo_cpu_time_mean_ms"), 1.5, 1e-9);
  EXPECT_EQ(m.at("submaps"), 3);
  EXPECT_NEAR(m.at("map_on_walls"), 1.0, 1e-9);
  EXPECT_NEAR(m.at("coverage"), 1.0, 1e-9);
  EXPECT_NEAR(m.at("miou"), 1.0, 1e-9);
  EXPECT_NEAR(m.at("mdte_m"), 0.0, 1e-9);
  // metrics.json: sorted keys, integers as integers.
  const std::string json = MetricsJson(m);
  EXPECT_NE(json.find("\"false_closures\": 1,"), std::string::npos) << json;
  EXPECT_LT(json.find("\"ate_m\""), json.find("\"coverage\"")) << json;
}

TEST(EvaluateRun, AMapDrawnWhereTheKeyframesAreNotIsOffTheWalls) {
  TempDir dir;
  const std::string run = dir.path() + "/run";
  std::filesystem::create_directories(run);
  WriteRoom(dir.path() + "/plan", 0.0, 0.0);
  // The keyframes say the map frame sits 0.3 m further along x than the map's drawing does: every wall of
  // the map lands 0.3 m off the plan's, except where the shifted walls cross the plan's.
  WriteRoom(run + "/map", -0.5, -1.5);
  WriteTrajectories(run, -0.3);
  EvaluateOptions o;
  o.plan = dir.path() + "/plan.yaml";
  const Metrics m = EvaluateRun(run, o);
  EXPECT_NEAR(m.at("ate_m"), 0.0, 1e-9);  // a rigid offset is no trajectory error
  EXPECT_LT(m.at("map_on_walls"), 0.6);
  EXPECT_EQ(m.count("miou"), 0u);           // no reference given
  EXPECT_EQ(m.count("loop_closures"), 0u);  // no pose_graph.json
}

TEST(EvaluateRun, BadFilesAreNamed) {
  TempDir dir;
  dir.Write("ground_truth.csv", "stamp_ns,x,y,yaw\n0,1,2,0\n100,1,2,zero\n");
  try {
    EvaluateRun(dir.path());
    FAIL() << "accepted a malformed row";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ground_truth.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(":3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(EvaluateRun(dir.path() + "/absent"), common::InputError);
  TempDir other;
  other.Write("pose_graph.json", "{\"closures\": [");
  EXPECT_THROW(EvaluateRun(other.path()), common::InputError);
  TempDir no_ref;
  WriteRoom(no_ref.path() + "/map", 0, 0);
  EvaluateOptions o;
  o.reference_dir = dir.path();  // has no map.yaml
  EXPECT_THROW(EvaluateRun(no_ref.path(), o), common::InputError);
}

TEST(RenderMap, DrawsTheDriveButNotAJumpBetweenTwoPoses) {
  // 8 x 4 m free at 5 cm; the robot drives 0.3 m steps along y = 1 from x = 1 to 3, then jumps (a
  // recovery's return to the dock) to (6, 3) and drives on to x = 7.
  Grid map;
  map.width = 160;
  map.height = 80;
  map.data.assign(static_cast<std::size_t>(map.width) * map.height, 0);
  std::vector<Pose2> trajectory;
  for (double x = 1.0; x <= 3.0 + 1e-9; x += 0.25) trajectory.push_back({x, 1.0, 0.0});
  for (double x = 6.0; x <= 7.0 + 1e-9; x += 0.25) trajectory.push_back({x, 3.0, 0.0});
  const sim::RgbImage img = RenderMap(map, trajectory, 1);
  const auto pixel = [&](double x, double y) {
    const int col = map.Col(x), row = map.Row(y);
    const std::size_t k = 3 * (static_cast<std::size_t>(map.height - 1 - row) * img.width + col);
    return std::array<int, 3>{img.rgb[k], img.rgb[k + 1], img.rgb[k + 2]};
  };
  const std::array<int, 3> free{210, 230, 255}, centre{150, 100, 0};
  EXPECT_EQ(pixel(2.0, 1.0), centre);  // on the drive
  EXPECT_EQ(pixel(6.5, 3.0), centre);
  EXPECT_EQ(pixel(4.5, 2.0), free);  // halfway along the jump: nothing drawn
  // Joined when the limit allows the jump.
  const sim::RgbImage joined = RenderMap(map, trajectory, 1, 0.17, 10.0);
  const std::size_t k = 3 * (static_cast<std::size_t>(map.height - 1 - map.Row(2.0)) * joined.width + map.Col(4.5));
  EXPECT_EQ(joined.rgb[k], 150);
}

TEST(PoseAt, NearestWithinTolerance) {
  const std::vector<StampedPose> t = {{0, {0, 0, 0}}, {100, {1, 0, 0}}, {200, {2, 0, 0}}};
  EXPECT_EQ(PoseAt(t, 140, 50)->x, 1);
  EXPECT_EQ(PoseAt(t, 160, 50)->x, 2);
  EXPECT_FALSE(PoseAt(t, 300, 50));
  EXPECT_FALSE(PoseAt({}, 0, 50));
}

}  // namespace
}  // namespace ralc::evaluation
