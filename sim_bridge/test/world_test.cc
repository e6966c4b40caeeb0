#include "sim_bridge/core/world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "components/common/core/errors.h"
#include "sim_bridge/test/test_plans.h"

namespace ralc::sim {
namespace {

using testing::MakeRoom;

constexpr double kDt = 0.05;

void Drive(SimWorld& w, double v, double om, double seconds) {
  w.SetCommand(v, om);
  for (int i = 0; i < static_cast<int>(std::lround(seconds / kDt)); ++i) w.Step(kDt, 5);
}

TEST(DiffDrive, StraightLineFollowsTheAccelerationRamp) {
  SimWorld w(MakeRoom(10, 10), RobotOptions{}, Pose2{2, 5, 0});
  Drive(w, 0.3, 0, 3.0);
  // 0.3 m/s reached after 0.3 s at 1 m/s^2: 0.9 m minus the 0.045 m lost on the ramp.
  const Pose2 p = w.RobotPose();
  EXPECT_NEAR(p.x, 2 + 0.855, 0.01);
  EXPECT_NEAR(p.y, 5, 1e-3);
  EXPECT_NEAR(p.yaw, 0, 1e-3);
  EXPECT_NEAR(w.LinearSpeed(), 0.3, 1e-3);
  EXPECT_EQ(w.collisions(), 0);
  // Wheels turned by distance / radius.
  EXPECT_NEAR(w.wheels().left_angle_rad, 0.855 / 0.035, 0.3);
  EXPECT_NEAR(w.wheels().right_angle_rad, w.wheels().left_angle_rad, 1e-6);
}

TEST(DiffDrive, TurnInPlaceAndArc) {
  SimWorld w(MakeRoom(10, 10), RobotOptions{}, Pose2{5, 5, 0});
  Drive(w, 0, 1.0, 1.5);
  // 1 rad/s reached after 0.25 s at 4 rad/s^2: 1.5 rad minus 0.125.
  EXPECT_NEAR(w.RobotPose().yaw, 1.375, 0.01);
  EXPECT_NEAR(w.RobotPose().x, 5, 1e-3);
  EXPECT_GT(w.wheels().right_angle_rad, 0);
  EXPECT_LT(w.wheels().left_angle_rad, 0);

  SimWorld arc(MakeRoom(10, 10), RobotOptions{}, Pose2{5, 3, 0});
  // Radius v / w = 0.5 m; after the ramps it stays on a circle of that radius around its centre.
  arc.SetCommand(0.2, 0.4);
  for (int i = 0; i < 40; ++i) arc.Step(kDt, 5);
  std::vector<Pose2> poses;
  for (int i = 0; i < 60; ++i) {
    arc.Step(kDt, 5);
    poses.push_back(arc.RobotPose());
  }
  // The centre of curvature is 0.5 m to the left of every pose.
  const double cx = poses[0].x - 0.5 * std::sin(poses[0].yaw), cy = poses[0].y + 0.5 * std::cos(poses[0].yaw);
  for (const auto& p : poses) EXPECT_NEAR(std::hypot(p.x - cx, p.y - cy), 0.5, 0.01);
}

TEST(DiffDrive, LimitsAreEnforced) {
  RobotOptions o;
  SimWorld w(MakeRoom(20, 20), o, Pose2{2, 10, 0});
  Drive(w, 5.0, 0, 3.0);
  EXPECT_LE(w.LinearSpeed(), o.max_linear_speed_m_s + 1e-6);
  EXPECT_NEAR(w.LinearSpeed(), o.max_linear_speed_m_s, 1e-3);
  // Turning at full speed needs more than the wheel limit: both scale down together.
  Drive(w, 0.5, 2.0, 0.5);
  EXPECT_LE(std::abs(w.wheels().right_speed_rad_s), o.max_wheel_speed_rad_s + 1e-9);
  EXPECT_LE(std::abs(w.wheels().left_speed_rad_s), o.max_wheel_speed_rad_s + 1e-9);
}

TEST(DiffDrive, AWallStopsTheRobotAndCountsACollision) {
  SimWorld w(MakeRoom(3, 3), RobotOptions{}, Pose2{1.5, 1.5, 0});
  Drive(w, 0.4, 0, 8.0);
  const Pose2 p = w.RobotPose();
  EXPECT_LE(p.x, 3.0 - 0.17 + 0.01) << "the robot went through the wall";
  EXPECT_GE(p.x, 3.0 - 0.17 - 0.02) << "the robot stopped short of the wall";
  EXPECT_EQ(w.collisions(), 1);
  EXPECT_TRUE(w.InContact());
  EXPECT_NEAR(w.LinearSpeed(), 0, 0.02);
  // Wheels keep spinning against the wall (encoders see slip).
  EXPECT_GT(w.wheels().left_angle_rad, 3.0 / 0.035);
  Drive(w, -0.3, 0, 1.0);
  EXPECT_FALSE(w.InContact());
  EXPECT_EQ(w.collisions(), 1);
}

TEST(RayCast, MatchesAnalyticDistancesInABoxRoom) {
  SimWorld w(MakeRoom(4, 3), RobotOptions{}, Pose2{1, 1, 0});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(0.3, 3.7), uy(0.3, 2.7), ua(-M_PI, M_PI);
  for (int i = 0; i < 200; ++i) {
    const double x = ux(rng), y = uy(rng), a = ua(rng);
    // Distance to the box [0,4] x [0,3] from inside along a.
    double t = 1e9;
    if (std::cos(a) > 1e-9) t = std::min(t, (4 - x) / std::cos(a));
    if (std::cos(a) < -1e-9) t = std::min(t, -x / std::cos(a));
    if (std::sin(a) > 1e-9) t = std::min(t, (3 - y) / std::sin(a));
    if (std::sin(a) < -1e-9) t = std::min(t, -y / std::sin(a));
    const auto d = w.RayCast(x, y, a, 10.0);
    ASSERT_TRUE(d.has_value());
    EXPECT_NEAR(*d, t, 1e-3) << "from " << x << "," << y << " at " << a;
  }
  EXPECT_FALSE(w.RayCast(2, 1.5, 0, 1.0).has_value()) << "wall beyond max range";
  // The robot's own body is transparent to its sensors.
  EXPECT_NEAR(*w.RayCast(1, 1, M_PI, 5.0), 1.0, 1e-3);
}

TEST(Obstacles, AppearInRaysAndBlockAndCanBeRemoved) {
  SimWorld w(MakeRoom(6, 3), RobotOptions{}, Pose2{1, 1.5, 0});
  EXPECT_NEAR(*w.RayCast(1, 1.5, 0, 10), 5.0, 1e-3);
  const int id = w.AddObstacle(3.0, 1.5, 0.25, 0.5, 0);
  EXPECT_NEAR(*w.RayCast(1, 1.5, 0, 10), 1.75, 1e-3);
  EXPECT_FALSE(w.IsFree(3.0, 1.5, 0.1));
  Drive(w, 0.4, 0, 6.0);
  EXPECT_LE(w.RobotPose().x, 2.75 - 0.17 + 0.01);
  EXPECT_EQ(w.collisions(), 1);
  EXPECT_TRUE(w.RemoveObstacle(id));
  EXPECT_FALSE(w.RemoveObstacle(id));
  EXPECT_NEAR(*w.RayCast(1, 1.5, 0, 10), 5.0, 1e-3);
}

TEST(Teleport, MovesTheRobotOnlyToFreePoses) {
  SimWorld w(MakeRoom(4, 4), RobotOptions{}, Pose2{1, 1, 0});
  Drive(w, 0.3, 0.2, 1.0);
  EXPECT_TRUE(w.Teleport(Pose2{3, 3, 1.0}));
  EXPECT_NEAR(w.RobotPose().x, 3, 1e-6);
  EXPECT_NEAR(w.RobotPose().yaw, 1.0, 1e-6);
  EXPECT_NEAR(w.LinearSpeed(), 0, 1e-9);
  EXPECT_FALSE(w.Teleport(Pose2{0.05, 2, 0})) << "inside the wall's reach";
}

TEST(Dock, ChosenFarFromWallsAndRejectedInsideOne) {
  const FloorPlan room = MakeRoom(4, 2);
  const Pose2 dock = ChooseDock(room);
  EXPECT_NEAR(dock.y, 1.0, 0.06);
  EXPECT_NEAR(dock.x, 2.0, 0.06) << "ties broken towards the centre";
  const auto clearance = ClearanceMap(room);
  EXPECT_NEAR(clearance[static_cast<std::size_t>(room.Row(1.0)) * room.width + room.Col(2.0)], 1.0, 0.08);
  try {
    SimWorld w(room, RobotOptions{}, Pose2{0.1, 1, 0});
    FAIL() << "dock in the wall's reach accepted";
  } catch (const common::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("key 'dock'"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ralc::sim
