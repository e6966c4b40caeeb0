#include "components/sensing/core/submap_builder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>

#include "sim_bridge/core/floor_plan.h"
#include "sim_bridge/core/simulator.h"
#include "sim_bridge/core/tour.h"

namespace ralc::sensing {
namespace {

SensingOptions NoMount() {
  SensingOptions o;
  o.depth_mount = {0.0, 0.0, 0.0};
  return o;
}

// Three rays from the origin along +x, +y and -x: a hit at 2 m, no return, a dropout.
Scan ThreeRays(TimeNs t) {
  Scan s;
  s.stamp_ns = t;
  s.angle_min_rad = 0;
  s.angle_increment_rad = M_PI / 2;
  s.range_min_m = 0.2;
  s.range_max_m = 4.0;
  s.ranges = {2.0f, std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()};
  return s;
}

std::int8_t CellAt(const Grid& g, double x, double y) {
  const int c = static_cast<int>(std::floor((x - g.origin_x) / g.resolution_m));
  const int r = static_cast<int>(std::floor((y - g.origin_y) / g.resolution_m));
  if (c < 0 || r < 0 || c >= g.width || r >= g.height) return -1;
  return g.at(c, r);
}

TEST(SubmapBuilder, RaysMarkFreeSpaceAndTheirEndpoint) {
  SubmapBuilder b(NoMount());
  b.AddOdometry(0, Pose2{});
  b.AddKeyframe(0, 0, Pose2{});
  b.AddScan(ThreeRays(0));
  const auto out = b.Flush();
  ASSERT_EQ(out.size(), 1u);
  const Grid& g = out[0].grid;
  EXPECT_EQ(out[0].keyframe_id, 0u);
  EXPECT_FALSE(out[0].finished);
  EXPECT_EQ(g.resolution_m, 0.05);
  EXPECT_GT(CellAt(g, 2.01, 0.01), 50) << "the hit";
  for (const double x : {0.3, 1.0, 1.8}) {
    const int v = CellAt(g, x, 0.01);
    EXPECT_GE(v, 0) << x;
    EXPECT_LT(v, 50) << "free along the ray at " << x;
  }
  // The ray without return: free up to max range, nothing occupied.
  for (const double y : {0.5, 2.0, 3.8}) {
    const int v = CellAt(g, 0.01, y);
    EXPECT_GE(v, 0) << y;
    EXPECT_LT(v, 50) << y;
  }
  EXPECT_EQ(CellAt(g, 0.01, 4.3), -1);
  // The dropout (-x) says nothing.
  EXPECT_EQ(CellAt(g, -1.0, 0.01), -1);
  EXPECT_EQ(b.stats().scans_inserted, 1u);
}

TEST(SubmapBuilder, ScansArePlacedByTheOdometryRelativeToTheSubmapsKeyframe) {
  SensingOptions o = NoMount();
  o.max_odometry_gap_s = 2.0;  // samples 1 s apart here
  SubmapBuilder b(o);
  // The keyframe at (1, 1) facing +y; the scan 0.5 s later at (1, 2) facing +y, between two odometry
  // samples: in the submap frame it is 1 m ahead (+x of the keyframe), and its +x ray points along +x too.
  const Pose2 kf{1, 1, M_PI / 2};
  b.AddOdometry(0, kf);
  b.AddKeyframe(7, 0, kf);
  b.AddOdometry(1'000'000'000, Pose2{1, 3, M_PI / 2});
  b.AddScan(ThreeRays(500'000'000));
  const auto out = b.Flush();
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].keyframe_id, 7u);
  EXPECT_GT(CellAt(out[0].grid, 3.01, 0.01), 50) << "hit 2 m beyond the scan's position, 1 m ahead";
  // A scan newer than the odometry waits.
  b.AddScan(ThreeRays(2'000'000'000));
  EXPECT_TRUE(b.Flush().empty());
  b.AddOdometry(2'100'000'000, Pose2{1, 3, M_PI / 2});
  EXPECT_EQ(b.Flush().size(), 1u);
  EXPECT_EQ(b.stats().scans_inserted, 2u);
  // Odometry too sparse around a scan: dropped, counted.
  b.AddScan(ThreeRays(6'000'000'000));
  b.AddOdometry(9'000'000'000, Pose2{1, 3, M_PI / 2});
  b.Flush();
  EXPECT_EQ(b.stats().scans_dropped, 1u);
}

TEST(SubmapBuilder, NewSubmapsByKeyframeCountAndDistanceAndOnRevisits) {
  SensingOptions o = NoMount();
  o.keyframes_per_submap = 3;
  o.submap_distance_m = 100;
  SubmapBuilder b(o);
  // Back and forth along x: 0, 0.3, ..., 1.5 and back: a keyframe each 0.3 m.
  std::vector<double> xs;
  for (int k = 0; k <= 5; ++k) xs.push_back(0.3 * k);
  for (int k = 4; k >= 0; --k) xs.push_back(0.3 * k);
  std::vector<std::uint64_t> finished;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const TimeNs t = static_cast<TimeNs>(k) * 1'000'000'000;
    b.AddOdometry(t, Pose2{xs[k], 0, 0});
    b.AddKeyframe(k, t, Pose2{xs[k], 0, 0});
    b.AddScan(ThreeRays(t));
    for (const auto& s : b.Flush()) {
      if (s.finished) finished.push_back(s.submap_id);
    }
  }
  // 11 keyframes, a new submap every 3: submaps at keyframes 0, 3, 6, 9 — coming back adds submaps.
  EXPECT_EQ(b.stats().submaps, 4u);
  EXPECT_EQ(finished, (std::vector<std::uint64_t>{0, 1, 2}));
  // By distance: every 0.5 m with one keyframe each 0.3 m -> a new submap every second keyframe.
  o.keyframes_per_submap = 1000;
  o.submap_distance_m = 0.5;
  SubmapBuilder d(o);
  for (int k = 0; k < 10; ++k) {
    d.AddOdometry(k, Pose2{0.3 * k, 0, 0});
    d.AddKeyframe(k, k, Pose2{0.3 * k, 0, 0});
  }
  EXPECT_EQ(d.stats().submaps, 5u);
}

// The simulator's depth camera through the builder, submaps placed at the true keyframe poses: their
// occupied cells lie on the plan's walls and their free cells in its free space.
TEST(SubmapBuilder, SubmapsOfTheSimulatedHomeMatchThePlan) {
  const sim::FloorPlan plan = sim::LoadPlan("home", sim::DefaultPlansDir());
  sim::SimOptions so;
  so.seed = 2;
  sim::Simulator simulator(plan, so);
  SensingOptions o;
  o.depth_mount = so.depth.mount;
  SubmapBuilder b(o);
  sim::Tour tour(plan, simulator.dock(), 2);
  std::map<std::uint64_t, Pose2> keyframes;  // id -> true pose (odometry = ground truth here)
  std::map<std::uint64_t, SubmapData> submaps;
  Pose2 last_kf;
  std::uint64_t next_kf = 0;
  for (int k = 0; k < 60 * 20; ++k) {
    const auto [v, w] = tour.Command(simulator.world().RobotPose());
    simulator.Command(v, w);
    const sim::TickOutput out = simulator.Tick();
    for (const auto& g : out.ground_truth) {
      const Pose2 p{g.pose.x, g.pose.y, g.pose.yaw};
      b.AddOdometry(g.stamp_ns, p);
      if (next_kf == 0 || std::hypot(p.x - last_kf.x, p.y - last_kf.y) > 0.3) {
        b.AddKeyframe(next_kf, g.stamp_ns, p);
        keyframes[next_kf++] = p;
        last_kf = p;
      }
    }
    for (const auto& d : out.depth) {
      b.AddScan(Scan{d.stamp_ns, d.angle_min_rad, d.angle_increment_rad, d.range_min_m, d.range_max_m, d.ranges});
    }
    for (auto& s : b.Flush()) submaps[s.submap_id] = std::move(s);
  }
  ASSERT_GT(submaps.size(), 5u);
  EXPECT_GT(b.stats().scans_inserted, 500u);
  // Every known cell of every submap, in the map frame, against the plan.
  std::size_t occupied = 0, occupied_on_walls = 0, free = 0, free_in_free = 0;
  auto solid_near = [&](double x, double y) {
    const int c = static_cast<int>(std::floor((x - plan.origin_x) / plan.resolution_m));
    const int r = static_cast<int>(std::floor((y - plan.origin_y) / plan.resolution_m));
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        if (plan.Solid(c + dc, r + dr)) return true;
      }
    }
    return false;
  };
  for (const auto& [id, s] : submaps) {
    const Pose2& kf = keyframes.at(s.keyframe_id);
    const double co = std::cos(kf.theta), si = std::sin(kf.theta);
    for (int r = 0; r < s.grid.height; ++r) {
      for (int c = 0; c < s.grid.width; ++c) {
        const int v = s.grid.at(c, r);
        if (v < 0) continue;
        const double lx = s.grid.origin_x + (c + 0.5) * s.grid.resolution_m;
        const double ly = s.grid.origin_y + (r + 0.5) * s.grid.resolution_m;
        const double x = kf.x + co * lx - si * ly, y = kf.y + si * lx + co * ly;
        if (v > 65) {
          ++occupied;
          occupied_on_walls += solid_near(x, y) ? 1 : 0;
        } else if (v < 35) {
          ++free;
          const int pc = static_cast<int>(std::floor((x - plan.origin_x) / plan.resolution_m));
          const int pr = static_cast<int>(std::floor((y - plan.origin_y) / plan.resolution_m));
          free_in_free += plan.Solid(pc, pr) ? 0 : 1;
        }
      }
    }
  }
  std::printf("%zu submaps; occupied cells on walls %zu / %zu, free cells in free space %zu / %zu\n", submaps.size(),
              occupied_on_walls, occupied, free_in_free, free);
  ASSERT_GT(occupied, 1000u);
  EXPECT_GT(static_cast<double>(occupied_on_walls) / occupied, 0.95);
  EXPECT_GT(static_cast<double>(free_in_free) / free, 0.97);
}

}  // namespace
}  // namespace ralc::sensing
