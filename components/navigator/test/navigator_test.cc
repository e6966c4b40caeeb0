// The navigator closed loop in the simulator (reaching a goal around a wall, unreachable goals, the
// reactive stop, the heartbeat, replanning, stuck and timeout), pure pursuit's steering, the options.
#include "components/navigator/core/navigator.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "components/common/core/errors.h"
#include "components/navigator/core/teleop_keys.h"
#include "sim_bridge/core/floor_plan.h"
#include "sim_bridge/core/sensors.h"
#include "sim_bridge/core/world.h"
#include "sim_bridge/test/test_plans.h"

namespace ralc::navigator {
namespace {

using common::NsToSeconds;
using common::SecondsToNs;
using sim::testing::MakeRoom;

constexpr double kDt = 0.05;  // 20 Hz control and physics ticks
constexpr TimeNs kStepNs = 50'000'000;

// The cells whose centres lie in [x0, x1] x [y0, y1] become solid.
void AddWall(sim::FloorPlan& p, double x0, double y0, double x1, double y1) {
  for (int r = 0; r < p.height; ++r) {
    for (int c = 0; c < p.width; ++c) {
      const double x = p.CellX(c), y = p.CellY(r);
      if (x >= x0 && x <= x1 && y >= y0 && y <= y1)
        p.cells[static_cast<std::size_t>(r) * p.width + c] = sim::Cell::kOccupied;
    }
  }
}

// The plan as the mapper would publish it: free 0, occupied 100, unknown -1.
grid::OccupancyGrid ToGrid(const sim::FloorPlan& p) { return sim::ToOccupancyGrid(p); }

Pose2 ToPose(const sim::Pose2& p) { return Pose2{p.x, p.y, p.yaw}; }

DepthScan ToScan(const sim::DepthScanData& d, const std::vector<double>& mount) {
  DepthScan s;
  s.angle_min_rad = d.angle_min_rad;
  s.angle_increment_rad = d.angle_increment_rad;
  s.range_min_m = d.range_min_m;
  s.range_max_m = d.range_max_m;
  s.ranges = d.ranges;
  s.mount = Pose2{mount[0], mount[1], mount[2]};
  return s;
}

// The closed loop: the simulated robot, its depth camera at 10 Hz, the navigator at 20 Hz with the ground
// truth pose, the map (`plan`, which may differ from the world) at 1 Hz and a heartbeat every tick.
struct Loop {
  Loop(const sim::FloorPlan& world_plan, const sim::Pose2& start, const NavigatorOptions& o = NavigatorOptions{})
      : plan(world_plan), world(world_plan, sim::RobotOptions{}, start), depth(sim::DepthOptions{}, 7), nav(o) {
    nav.SetMap(ToGrid(plan), now);
    nav.SetPose(ToPose(world.RobotPose()), now);
  }

  void Tick() {
    nav.SetPose(ToPose(world.RobotPose()), now);
    if (use_depth && tick % 2 == 0) nav.SetDepth(ToScan(depth.Measure(world, now), depth.options().mount), now);
    if (send_map && tick % 20 == 0) nav.SetMap(ToGrid(plan), now);
    if (heartbeats) nav.Heartbeat(now);
    const NavState before = nav.status().state;
    cmd = nav.Step(now);
    if (nav.status().state == NavState::kRecovering && before != NavState::kRecovering) ++recoveries;
    max_v = std::max(max_v, std::abs(cmd.v));
    max_w = std::max(max_w, std::abs(cmd.w));
    if (before == NavState::kFollowing && nav.status().state == NavState::kFollowing && cmd.v > 0 && last_v > 0) {
      max_dv = std::max(max_dv, std::abs(cmd.v - last_v));
    }
    last_v = cmd.v;
    world.SetCommand(cmd.v, cmd.w);
    world.Step(kDt, 5);
    max_body_v = std::max(max_body_v, std::abs(world.LinearSpeed()));
    max_body_w = std::max(max_body_w, std::abs(world.AngularSpeed()));
    now += kStepNs;
    ++tick;
  }

  bool Done() const {
    const NavState s = nav.status().state;
    return s == NavState::kReached || s == NavState::kFailed || s == NavState::kCanceled;
  }

  // Ticks until the goal ends or `seconds` pass; true when it ended.
  bool RunUntilDone(double seconds) {
    const TimeNs end = now + SecondsToNs(seconds);
    while (now < end) {
      Tick();
      if (Done()) return true;
    }
    return false;
  }

  double seconds() const { return NsToSeconds(now); }
  double DistanceTo(double x, double y) const {
    const auto p = world.RobotPose();
    return std::hypot(p.x - x, p.y - y);
  }

  sim::FloorPlan plan;
  sim::SimWorld world;
  sim::DepthCamera depth;
  Navigator nav;
  TimeNs now = 0;
  int tick = 0;
  bool heartbeats = true, send_map = true, use_depth = true;
  Command cmd;
  double last_v = 0;
  double max_v = 0, max_w = 0, max_dv = 0, max_body_v = 0, max_body_w = 0;
  int recoveries = 0;
};

double MaxY(const std::vector<std::pair<double, double>>& path) {
  double y = -1e9;
  for (const auto& p : path) y = std::max(y, p.second);
  return y;
}

TEST(NavigatorLoop, ReachesAGoalAroundAWallWithinTheLimits) {
  sim::FloorPlan plan = MakeRoom(6, 4);
  AddWall(plan, 2.9, 0.0, 3.1, 2.8);  // the way to the goal is around the wall's top end
  Loop loop(plan, sim::Pose2{1.0, 1.0, 0.0});
  loop.nav.SetGoal(1, Pose2{5.0, 1.0, 0.0}, 0.0, loop.now);
  ASSERT_EQ(loop.nav.status().state, NavState::kFollowing) << loop.nav.status().message;
  EXPECT_GT(MaxY(loop.nav.path()), 2.8);  // the plan goes around the wall
  double max_y = 0;
  while (!loop.Done() && loop.seconds() < 60) {
    loop.Tick();
    max_y = std::max(max_y, loop.world.RobotPose().y);
  }
  const Status& s = loop.nav.status();
  ASSERT_EQ(s.state, NavState::kReached) << s.message;
  EXPECT_EQ(s.goal_id, 1u);
  EXPECT_EQ(s.consecutive_failures, 0u);
  EXPECT_LT(loop.seconds(), 45.0);  // about 6 m at 0.3 m/s plus the turns
  EXPECT_GT(max_y, 2.8);
  for (int i = 0; i < 10; ++i) loop.Tick();  // at rest where it stopped
  EXPECT_EQ(loop.cmd.v, 0.0);
  EXPECT_LE(loop.DistanceTo(5.0, 1.0), 0.2);
  EXPECT_EQ(loop.world.collisions(), 0);
  const NavigatorOptions o;
  EXPECT_LE(loop.max_v, o.max_speed_m_s + 1e-12);
  EXPECT_LE(loop.max_w, o.max_turn_rad_s + 1e-12);
  EXPECT_LE(loop.max_body_v, o.max_speed_m_s + 1e-3);
  EXPECT_LE(loop.max_body_w, o.max_turn_rad_s + 1e-3);
  EXPECT_LE(loop.max_dv, o.max_accel_m_s2 * kDt + 1e-9);  // accelerating and slowing while following
  EXPECT_GT(loop.max_v, 0.25);                            // and it did drive at speed
}

TEST(NavigatorLoop, TurnsTheCornerOfANarrowCorridorWithoutTouchingIt) {
  // An L-shaped corridor 0.8 m wide: the shortened path's corner lies on the inflated inside corner.
  sim::FloorPlan plan = MakeRoom(5, 5);
  AddWall(plan, 0.0, 1.3, 3.2, 5.0);  // leaves y 0.5 .. 1.3 free up to x = 3.2
  AddWall(plan, 0.0, 0.0, 5.0, 0.5);
  AddWall(plan, 4.0, 0.0, 5.0, 5.0);  // and x 3.2 .. 4.0 free up to the top
  Loop loop(plan, sim::Pose2{0.7, 0.9, 0.0});
  loop.nav.SetGoal(13, Pose2{3.6, 4.3, 0.0}, 0.0, loop.now);
  ASSERT_EQ(loop.nav.status().state, NavState::kFollowing) << loop.nav.status().message;
  double min_clearance = 1e9;
  while (!loop.Done() && loop.seconds() < 60) {
    loop.Tick();
    const auto p = loop.world.RobotPose();
    // Distance from the robot's disc to the inside corner (3.2, 1.3).
    min_clearance = std::min(min_clearance, std::hypot(p.x - 3.2, p.y - 1.3) - 0.17);
  }
  EXPECT_EQ(loop.nav.status().state, NavState::kReached) << loop.nav.status().message;
  EXPECT_EQ(loop.world.collisions(), 0);
  EXPECT_GT(min_clearance, 0.0);
}

TEST(NavigatorLoop, MakesAHairpinTurnAroundTheEndOfAThinWall) {
  // Pure pursuit cuts corners; around the end of a 10 cm wall the lookahead point is on the far side of it
  // while the robot is still beside it: turning on the spot keeps the disc off the wall's end.
  sim::FloorPlan plan = MakeRoom(6, 4);
  AddWall(plan, 2.95, 0.0, 3.05, 2.5);
  Loop loop(plan, sim::Pose2{2.5, 1.0, M_PI / 2});
  loop.nav.SetGoal(14, Pose2{3.5, 1.0, 0.0}, 0.0, loop.now);
  ASSERT_EQ(loop.nav.status().state, NavState::kFollowing) << loop.nav.status().message;
  double min_clearance = 1e9;
  while (!loop.Done() && loop.seconds() < 60) {
    loop.Tick();
    const auto p = loop.world.RobotPose();
    // From the robot's disc to the wall's top end, the segment x 2.95 .. 3.05 at y = 2.5.
    const double dx = std::max(0.0, std::abs(p.x - 3.0) - 0.05), dy = std::max(0.0, p.y - 2.5);
    min_clearance = std::min(min_clearance, (p.y < 2.5 ? std::abs(p.x - 3.0) - 0.05 : std::hypot(dx, dy)) - 0.17);
  }
  EXPECT_EQ(loop.nav.status().state, NavState::kReached) << loop.nav.status().message;
  EXPECT_EQ(loop.world.collisions(), 0);
  EXPECT_GT(min_clearance, 0.0);
}

// The near-field guard, kinematically: a return seen 0.3 m back (a corner of something the map does not
// have) lies beside the robot's front now, where the depth camera is blind (outside its field of view and
// inside its minimum range). The goal is to the left front: pure pursuit drives an arc into it. The poses
// reach the navigator `lag_ticks` control ticks after their stamps (odometry's pipeline). Returns the
// smallest distance between the robot's disc and the point over the approach.
double ClosestApproachToABlindSpotPoint(double near_field_memory_s, int lag_ticks = 0) {
  grid::OccupancyGrid g;
  g.width = g.height = 100;                                        // 5 m at 5 cm
  g.data.assign(static_cast<std::size_t>(g.width) * g.height, 0);  // all free: the map has nothing there
  NavigatorOptions o;
  o.near_field_memory_s = near_field_memory_s;
  Navigator nav(o);
  nav.SetMap(g, 0);
  const Pose2 mount{0.12, 0.0, 0.0};
  const double px = 1.15, py = 1.13;  // the point; (0.15, 0.13) from the robot's centre when the test starts
  DepthScan seen;                     // one ray from 0.3 m back
  const double sx = 0.7 + mount.x, sy = 1.0;
  seen.angle_min_rad = std::atan2(py - sy, px - sx);
  seen.range_min_m = 0.2;
  seen.range_max_m = 4.0;
  seen.ranges = {static_cast<float>(std::hypot(px - sx, py - sy))};
  seen.mount = mount;
  nav.SetPose(Pose2{0.7, 1.0, 0.0}, 0);
  nav.SetDepth(seen, 0);
  DepthScan blind = seen;  // nothing in view now
  blind.ranges = {std::numeric_limits<float>::infinity()};
  Pose2 pose{1.0, 1.0, 0.0};
  TimeNs now = kStepNs;
  nav.SetPose(pose, now);
  nav.SetGoal(21, Pose2{2.2, 1.9, 0.0}, 0.0, now);
  double closest = 1e9;
  std::vector<Pose2> past(static_cast<std::size_t>(lag_ticks) + 1, pose);  // the last lag_ticks + 1 poses
  for (int i = 0; i < 100 && nav.status().state == NavState::kFollowing; ++i) {
    past.erase(past.begin());
    past.push_back(pose);
    nav.SetPose(past.front(), now, now - lag_ticks * kStepNs);
    nav.Heartbeat(now);
    if (i % 2 == 0) nav.SetDepth(blind, now);
    const Command c = nav.Step(now);
    pose.x += c.v * std::cos(pose.theta) * kDt;
    pose.y += c.v * std::sin(pose.theta) * kDt;
    pose.theta += c.w * kDt;
    closest = std::min(closest, std::hypot(px - pose.x, py - pose.y) - o.costmap.robot_radius_m);
    now += kStepNs;
  }
  return closest;
}

TEST(Navigator, TheNearFieldGuardForgetsAReturnARayPassesThroughButNotOneOutOfView) {
  NavigatorOptions o;
  Navigator nav(o);
  DepthScan scan;  // three rays: -0.3, 0, +0.3 rad
  scan.angle_min_rad = -0.3;
  scan.angle_increment_rad = 0.3;
  scan.range_min_m = 0.2;
  scan.range_max_m = 4.0;
  scan.ranges = {0.5f, 0.4f, 0.5f};
  nav.SetPose(Pose2{0, 0, 0}, 0);
  nav.SetDepth(scan, 0);
  EXPECT_EQ(nav.near_field_points(), 3u);
  // Turned away: nothing in view, nothing forgotten (the time limit is long).
  DepthScan empty = scan;
  empty.ranges.assign(3, std::numeric_limits<float>::infinity());
  nav.SetPose(Pose2{0, 0, 2.0}, SecondsToNs(10));
  nav.SetDepth(empty, SecondsToNs(10));
  EXPECT_EQ(nav.near_field_points(), 3u);
  // Back: the middle ray now reaches past its old return (moved away), a dropout (NaN) proves nothing.
  DepthScan later = scan;
  later.ranges = {std::numeric_limits<float>::quiet_NaN(), 1.5f, 0.5f};
  nav.SetPose(Pose2{0, 0, 0}, SecondsToNs(11));
  nav.SetDepth(later, SecondsToNs(11));
  EXPECT_EQ(nav.near_field_points(), 2u) << "the middle one forgotten (its new return at 1.5 m is too far to keep)";
  DepthScan open = empty;  // nothing within range, but for a dropout on the left
  open.ranges[0] = std::numeric_limits<float>::quiet_NaN();
  nav.SetPose(Pose2{0, 0, 0}, SecondsToNs(12));
  nav.SetDepth(open, SecondsToNs(12));
  EXPECT_EQ(nav.near_field_points(), 1u) << "only the one behind the dropout is left";
  // And all of them after near_field_memory_s.
  nav.SetPose(Pose2{0, 0, 2.0}, SecondsToNs(12 + o.near_field_memory_s + 1));
  nav.SetDepth(empty, SecondsToNs(12 + o.near_field_memory_s + 1));
  EXPECT_EQ(nav.near_field_points(), 0u);
}

// An obstacle's corner: the ray nearest to a kept return passes a few millimetres beside it while its
// neighbour, within kNearClearWidth (3 cm) of it, still hits the obstacle. One ray clear is no proof: the
// return stays (forgotten, it would no longer hold back a disc turning into the corner). All of the rays
// near it clear: it goes.
TEST(Navigator, TheNearFieldGuardKeepsACornerOnlyTheNearestRayPassesBeside) {
  NavigatorOptions o;
  Navigator nav(o);
  DepthScan scan;  // a camera's 1-degree rays, 21 of them: -10 .. +10 degrees
  const double inc = M_PI / 180;
  scan.angle_min_rad = -10 * inc;
  scan.angle_increment_rad = inc;
  scan.range_min_m = 0.2;
  scan.range_max_m = 4.0;
  const float inf = std::numeric_limits<float>::infinity();
  scan.ranges.assign(21, inf);
  scan.ranges[10] = 0.5f;  // the corner, straight ahead at 0.5 m
  nav.SetPose(Pose2{0, 0, 0}, 0);
  nav.SetDepth(scan, 0);
  ASSERT_EQ(nav.near_field_points(), 1u);
  // Turned by 0.4 degrees: the nearest ray (index 10, now 0.4 degrees, 3.5 mm, beside the corner) grazes
  // past it; the next one to the right (0.6 degrees, 5 mm, the other way) hits the block's side at 0.5 m.
  DepthScan graze = scan;
  graze.ranges.assign(21, inf);
  graze.ranges[9] = 0.5f;
  nav.SetPose(Pose2{0, 0, 0.4 * inc}, SecondsToNs(1));
  nav.SetDepth(graze, SecondsToNs(1));
  EXPECT_EQ(nav.near_field_points(), 2u) << "the corner kept, beside the side's new return";
  // Every ray within 3 cm of both goes past them: the block moved away.
  DepthScan clear = scan;
  clear.ranges.assign(21, 3.0f);
  nav.SetPose(Pose2{0, 0, 0.4 * inc}, SecondsToNs(2));
  nav.SetDepth(clear, SecondsToNs(2));
  EXPECT_EQ(nav.near_field_points(), 0u);
  // A band partly out of view proves nothing: a return 0.5 degrees inside the field's edge stays.
  DepthScan edge = scan;
  edge.ranges.assign(21, inf);
  edge.ranges[20] = 0.5f;
  nav.SetPose(Pose2{0, 0, 0}, SecondsToNs(3));
  nav.SetDepth(edge, SecondsToNs(3));
  ASSERT_EQ(nav.near_field_points(), 1u);
  nav.SetPose(Pose2{0, 0, 0.5 * inc}, SecondsToNs(4));
  nav.SetDepth(clear, SecondsToNs(4));
  EXPECT_EQ(nav.near_field_points(), 1u);
}

// Returns at negative map coordinates are kept like any others, by cells that do not collide across
// quadrants (the cell key once shifted a negative index left: undefined, UBSan's abort in the
// sanitizer build's explorations).
TEST(Navigator, TheNearFieldGuardKeepsReturnsInEveryQuadrant) {
  NavigatorOptions o;
  Navigator nav(o);
  DepthScan scan;
  scan.angle_min_rad = -0.3;
  scan.angle_increment_rad = 0.3;
  scan.range_min_m = 0.2;
  scan.range_max_m = 4.0;
  scan.ranges = {0.5f, 0.4f, 0.5f};
  common::TimeNs t = 0;
  // Facing away from the origin in each quadrant, and across both axes (facing -y from the origin: the
  // returns at x < 0, x = 0 and x > 0, y < 0). Only returns near the robot are kept: 3 each time.
  for (const auto& [x, y] : {std::pair{3.2, 4.7}, {-3.2, 4.7}, {-3.2, -4.7}, {3.2, -4.7}, {0.0, 0.0}}) {
    const double heading = x == 0 && y == 0 ? -M_PI / 2 : std::atan2(y, x);
    nav.SetPose(Pose2{x, y, heading}, t);
    nav.SetDepth(scan, t);
    EXPECT_EQ(nav.near_field_points(), 3u) << "at (" << x << ", " << y << ")";
    t += SecondsToNs(0.1);
  }
}

TEST(Navigator, TheNearFieldGuardKeepsTheDiscOffAReturnTheCameraNoLongerSees) {
  EXPECT_LT(ClosestApproachToABlindSpotPoint(0.0), 0.0) << "without the guard the arc runs into it";
  const double kept = ClosestApproachToABlindSpotPoint(NavigatorOptions{}.near_field_memory_s);
  EXPECT_GT(kept, 0.0);
  EXPECT_LT(kept, 0.05) << "and held up only when it had to be";
  // Poses 100 ms late: the guard checks where the commands sent since have taken the robot.
  EXPECT_GT(ClosestApproachToABlindSpotPoint(NavigatorOptions{}.near_field_memory_s, 2), 0.0);
}

TEST(NavigatorLoop, StartsBesideTheEndOfAThinWallAndGoesAroundItWithoutTouching) {
  // The robot stands just past the end of a 10 cm wall, its goal behind the wall: the shortened path turns
  // around the wall's end on the lethal boundary, and pure pursuit's full lookahead would cut inside it
  // (the case of a random tour in the built-in home plan that touched the wall).
  sim::FloorPlan plan = MakeRoom(6, 4);
  AddWall(plan, 0.0, 1.95, 3.25, 2.05);  // ends at x = 3.25
  Loop loop(plan, sim::Pose2{3.321, 2.306, 2.5});
  loop.nav.SetGoal(16, Pose2{0.8, 1.725, 0.0}, 0.0, loop.now);
  ASSERT_EQ(loop.nav.status().state, NavState::kFollowing) << loop.nav.status().message;
  double min_clearance = 1e9;
  while (!loop.Done() && loop.seconds() < 60) {
    loop.Tick();
    const auto p = loop.world.RobotPose();
    const double dx = std::max(0.0, p.x - 3.25), dy = std::max(0.0, std::abs(p.y - 2.0) - 0.05);
    min_clearance = std::min(min_clearance, std::hypot(dx, dy) - 0.17);
  }
  EXPECT_EQ(loop.nav.status().state, NavState::kReached) << loop.nav.status().message;
  EXPECT_EQ(loop.world.collisions(), 0);
  EXPECT_GT(min_clearance, 0.01);  // Box2D's polygon skin: contact begins 1 cm before the wall
}

TEST(NavigatorLoop, AGoalInAClosedOffAreaIsUnreachable) {
  sim::FloorPlan plan = MakeRoom(6, 4);
  AddWall(plan, 4.0, 2.0, 4.1, 4.0);  // a closed corner room around (5, 3)
  AddWall(plan, 4.0, 2.0, 6.0, 2.1);
  AddWall(plan, 1.8, 2.6, 2.8, 4.0);  // a 1 m block against the top wall
  Loop loop(plan, sim::Pose2{1.0, 1.0, 0.0});
  loop.nav.SetGoal(7, Pose2{5.0, 3.0, 0.0}, 0.2, loop.now);
  loop.RunUntilDone(1.0);
  const Status& s = loop.nav.status();
  EXPECT_EQ(s.state, NavState::kFailed);
  EXPECT_EQ(s.reason, FailReason::kUnreachable);
  EXPECT_TRUE(s.no_path_from_robot) << "no path from the robot to the closed room";
  EXPECT_NE(s.message.find("unreachable"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("(5.00, 3.00)"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("goal 7"), std::string::npos) << s.message;
  // The robot's side: the 6 m x 4 m room but the closed corner room, the block and the walls' inflation.
  const auto at = s.message.find(" m^2 reachable from the robot");
  ASSERT_NE(at, std::string::npos) << s.message;
  const double reachable = std::stod(s.message.substr(s.message.rfind('(', at) + 1));
  EXPECT_GT(reachable, 6.0) << s.message;
  EXPECT_LT(reachable, 24.0 - 4.0 - 1.4) << s.message;
  EXPECT_EQ(s.consecutive_failures, 1u);
  EXPECT_TRUE(loop.nav.path().empty());
  for (int i = 0; i < 10; ++i) {
    loop.Tick();
    EXPECT_EQ(loop.cmd.v, 0.0);
    EXPECT_EQ(loop.cmd.w, 0.0);
  }
  // In the middle of the block: no traversable cell within tolerance + 0.3 m to stand in for it.
  loop.nav.SetGoal(8, Pose2{2.3, 3.5, 0.0}, 0.05, loop.now);
  EXPECT_EQ(loop.nav.status().reason, FailReason::kUnreachable);
  EXPECT_FALSE(loop.nav.status().no_path_from_robot) << "the goal's side: its cell has no free cell near it";
  EXPECT_NE(loop.nav.status().message.find("(2.30, 3.50)"), std::string::npos) << loop.nav.status().message;
  EXPECT_EQ(loop.nav.status().consecutive_failures, 2u);
  // A reached goal resets the count.
  loop.nav.SetGoal(9, Pose2{2.0, 1.0, 0.0}, 0.2, loop.now);
  ASSERT_TRUE(loop.RunUntilDone(20.0));
  EXPECT_EQ(loop.nav.status().state, NavState::kReached) << loop.nav.status().message;
  EXPECT_EQ(loop.nav.status().consecutive_failures, 0u);
  // In the closed room's thin wall: the nearest traversable cell (0.25 m below, within 0.1 + 0.3 m) stands
  // in for it, and reaching that is reaching the goal.
  loop.nav.SetGoal(10, Pose2{5.0, 2.05, 0.0}, 0.1, loop.now);
  ASSERT_TRUE(loop.RunUntilDone(30.0));
  EXPECT_EQ(loop.nav.status().state, NavState::kReached) << loop.nav.status().message;
  EXPECT_NE(loop.nav.status().message.find("as close as the map allows"), std::string::npos);
  EXPECT_LT(loop.DistanceTo(5.0, 2.05), 0.4);
  EXPECT_EQ(loop.world.collisions(), 0);
}

TEST(NavigatorLoop, StopsBeforeAnUnmappedObstacleAndFailsBlocked) {
  const sim::FloorPlan plan = MakeRoom(6, 2);
  NavigatorOptions o;
  o.obstacle_memory_s = 0;  // without the memory: the same way in after every recovery
  Loop loop(plan, sim::Pose2{0.8, 1.0, 0.0}, o);
  loop.world.AddObstacle(2.5, 1.0, 0.1, 0.3, 0.0);  // the map does not have it; its face is at x = 2.4
  loop.nav.SetGoal(3, Pose2{5.0, 1.0, 0.0}, 0.0, loop.now);
  double min_gap = 1e9, max_x = 0, speed_at_first_stop = -1;
  bool stopped_while_following = false;
  while (!loop.Done() && loop.seconds() < 60) {
    const double speed = loop.world.LinearSpeed();
    loop.Tick();
    if (speed_at_first_stop < 0 && loop.cmd.v == 0 && loop.world.RobotPose().x > 1.5) speed_at_first_stop = speed;
    const auto p = loop.world.RobotPose();
    min_gap = std::min(min_gap, 2.4 - (p.x + 0.17));
    max_x = std::max(max_x, p.x);
    if (loop.nav.status().state == NavState::kFollowing && loop.cmd.v == 0 && p.x > 1.5 &&
        std::abs(loop.world.LinearSpeed()) < 1e-3) {
      stopped_while_following = true;
    }
  }
  const Status& s = loop.nav.status();
  EXPECT_EQ(s.state, NavState::kFailed) << s.message;
  EXPECT_EQ(s.reason, FailReason::kBlocked) << s.message;
  EXPECT_NE(s.message.find("blocked"), std::string::npos) << s.message;
  EXPECT_EQ(loop.recoveries, NavigatorOptions{}.max_recoveries);
  EXPECT_TRUE(stopped_while_following);
  EXPECT_EQ(loop.world.collisions(), 0);
  EXPECT_GT(max_x, 1.8);                // it drove up to the obstacle ...
  EXPECT_GT(min_gap, 0.1);              // ... and stopped well before it (stop distance 0.25 m),
  EXPECT_LT(speed_at_first_stop, 0.1);  // slowing down on the way rather than braking hard at the last moment
  EXPECT_LT(loop.seconds(), 40.0);
}

TEST(NavigatorLoop, RemembersWhatBlockedItAndGoesAroundWhatTheMapNeverShows) {
  const sim::FloorPlan plan = MakeRoom(6, 2.4);
  Loop loop(plan, sim::Pose2{0.8, 1.2, 0.0});
  loop.world.AddObstacle(2.5, 0.8, 0.15, 0.5, 0.0);  // y 0.3 .. 1.3 at x 2.35 .. 2.65: free above it
  loop.nav.SetGoal(5, Pose2{5.0, 1.2, 0.0}, 0.0, loop.now);
  EXPECT_LT(MaxY(loop.nav.path()), 1.3);  // straight through it, as the map has it (and always will)
  ASSERT_TRUE(loop.RunUntilDone(60.0));
  EXPECT_EQ(loop.nav.status().state, NavState::kReached) << loop.nav.status().message;
  EXPECT_GE(loop.recoveries, 1);  // blocked once: what it saw went into the costmap, the replan went around
  EXPECT_GT(loop.nav.remembered_obstacles(), 0u);
  EXPECT_EQ(loop.world.collisions(), 0);
  EXPECT_LE(loop.DistanceTo(5.0, 1.2), 0.2);
  // A later goal back through the same place plans around it from the start ...
  loop.nav.SetGoal(6, Pose2{0.8, 1.2, 0.0}, 0.0, loop.now);
  EXPECT_GT(MaxY(loop.nav.path()), 1.3) << loop.nav.status().message;
  // ... until the memory expires (obstacle_memory_s of map updates later).
  loop.nav.Cancel(loop.now);
  loop.now += SecondsToNs(NavigatorOptions{}.obstacle_memory_s + 1);
  loop.plan.cells[0] = sim::Cell::kFree;  // a different map, so that the navigator takes it
  loop.nav.SetMap(ToGrid(loop.plan), loop.now);
  EXPECT_EQ(loop.nav.remembered_obstacles(), 0u);
}

TEST(NavigatorLoop, StopsForAnUnmappedObstacleThenGoesAroundItOnceMapped) {
  sim::FloorPlan plan = MakeRoom(6, 2.4);
  Loop loop(plan, sim::Pose2{0.8, 1.2, 0.0});
  loop.world.AddObstacle(2.5, 0.8, 0.15, 0.5, 0.0);  // y 0.3 .. 1.3 at x 2.35 .. 2.65: free above it
  loop.nav.SetGoal(4, Pose2{5.0, 1.2, 0.0}, 0.0, loop.now);
  EXPECT_LT(MaxY(loop.nav.path()), 1.3);  // straight through it, as the map has it
  // Until the robot has stood in front of it for a second.
  double stopped_s = 0;
  while (stopped_s < 1.0 && loop.seconds() < 20) {
    loop.Tick();
    stopped_s = loop.cmd.v == 0 && loop.world.RobotPose().x > 1.5 ? stopped_s + kDt : 0;
  }
  ASSERT_GE(stopped_s, 1.0);
  EXPECT_EQ(loop.nav.status().state, NavState::kFollowing);
  EXPECT_EQ(loop.world.collisions(), 0);
  // The mapper has seen it: the next map blocks the path, the navigator replans around it at once.
  AddWall(loop.plan, 2.35, 0.3, 2.65, 1.3);
  loop.nav.SetMap(ToGrid(loop.plan), loop.now);
  EXPECT_GT(MaxY(loop.nav.path()), 1.5) << loop.nav.status().message;
  EXPECT_NE(loop.nav.status().message.find("blocked the path"), std::string::npos) << loop.nav.status().message;
  ASSERT_TRUE(loop.RunUntilDone(40.0));
  EXPECT_EQ(loop.nav.status().state, NavState::kReached) << loop.nav.status().message;
  EXPECT_EQ(loop.world.collisions(), 0);
  EXPECT_LE(loop.DistanceTo(5.0, 1.2), 0.2);
}

TEST(NavigatorLoop, ARecoveryDoesNotBackUpIntoAWallBehind) {
  // Blocked at once by an unmapped box ahead, with the room's west wall 8 cm behind the robot: the
  // recovery's back-up (0.15 m) must stop short of the wall, which the map has and the camera cannot see.
  const sim::FloorPlan plan = MakeRoom(6, 2);
  NavigatorOptions o;
  o.obstacle_memory_s = 0;
  Loop loop(plan, sim::Pose2{0.35, 1.0, 0.0}, o);
  loop.world.AddObstacle(0.85, 1.0, 0.1, 0.3, 0.0);  // its face at x = 0.75
  loop.nav.SetGoal(8, Pose2{5.0, 1.0, 0.0}, 0.0, loop.now);
  ASSERT_TRUE(loop.RunUntilDone(60.0));
  EXPECT_EQ(loop.nav.status().reason, FailReason::kBlocked) << loop.nav.status().message;
  EXPECT_GE(loop.recoveries, 1);
  EXPECT_EQ(loop.world.collisions(), 0);
}

TEST(NavigatorLoop, StopsWhenTheGoalSourceFallsSilent) {
  const sim::FloorPlan plan = MakeRoom(8, 3);
  Loop loop(plan, sim::Pose2{1.0, 1.5, 0.0});
  const NavigatorOptions o;
  loop.nav.SetGoal(5, Pose2{7.0, 1.5, 0.0}, 0.0, loop.now);
  while (loop.seconds() < 3.0) loop.Tick();
  ASSERT_EQ(loop.nav.status().state, NavState::kFollowing);
  loop.heartbeats = false;
  const double last_heartbeat = loop.seconds() - kDt;  // the last tick sent one
  // Still driving a little before the timeout ...
  while (loop.seconds() < last_heartbeat + o.heartbeat_timeout_s - 0.1) loop.Tick();
  EXPECT_EQ(loop.nav.status().state, NavState::kFollowing);
  EXPECT_GT(loop.cmd.v, 0.1);
  // ... and stopped within 0.1 s after it.
  while (loop.seconds() <= last_heartbeat + o.heartbeat_timeout_s + 0.1 && !loop.Done()) loop.Tick();
  EXPECT_LE(loop.seconds(), last_heartbeat + o.heartbeat_timeout_s + 0.1 + 1e-6);
  EXPECT_EQ(loop.nav.status().state, NavState::kFailed);
  EXPECT_EQ(loop.nav.status().reason, FailReason::kSourceSilent);
  EXPECT_EQ(loop.cmd.v, 0.0);
  EXPECT_EQ(loop.cmd.w, 0.0);
  EXPECT_NE(loop.nav.status().message.find("source_silent"), std::string::npos);
  for (int i = 0; i < 20; ++i) {
    loop.Tick();
    EXPECT_EQ(loop.cmd.v, 0.0);
  }
  EXPECT_EQ(loop.world.collisions(), 0);
}

TEST(NavigatorLoop, ReplansThroughAnotherOpeningWhenTheMapClosesTheRoute) {
  sim::FloorPlan plan = MakeRoom(8, 5);
  // A wall across the room at x = 4 with two openings: A at y 0.5 .. 1.5 (on the way), B at y 3.5 .. 4.5.
  AddWall(plan, 3.9, 0.0, 4.1, 0.5);
  AddWall(plan, 3.9, 1.5, 4.1, 3.5);
  AddWall(plan, 3.9, 4.5, 4.1, 5.0);
  Loop loop(plan, sim::Pose2{1.0, 1.0, 0.0});
  loop.nav.SetGoal(6, Pose2{7.0, 1.0, 0.0}, 0.0, loop.now);
  ASSERT_EQ(loop.nav.status().state, NavState::kFollowing);
  EXPECT_LT(MaxY(loop.nav.path()), 2.0);  // through A
  while (loop.world.RobotPose().x < 2.5 && loop.seconds() < 20) loop.Tick();
  ASSERT_EQ(loop.nav.status().state, NavState::kFollowing);
  // A door closes A: the world and the next map have it.
  loop.world.AddObstacle(4.0, 1.0, 0.1, 0.55, 0.0);
  AddWall(loop.plan, 3.9, 0.4, 4.1, 1.6);
  loop.nav.SetMap(ToGrid(loop.plan), loop.now);
  EXPECT_EQ(loop.nav.status().state, NavState::kFollowing);
  EXPECT_GT(MaxY(loop.nav.path()), 3.5) << loop.nav.status().message;  // through B, at once
  double max_y = 0;
  while (!loop.Done() && loop.seconds() < 90) {
    loop.Tick();
    max_y = std::max(max_y, loop.world.RobotPose().y);
  }
  EXPECT_EQ(loop.nav.status().state, NavState::kReached) << loop.nav.status().message;
  EXPECT_GT(max_y, 3.5);
  EXPECT_LE(loop.DistanceTo(7.0, 1.0), 0.2);
  EXPECT_EQ(loop.world.collisions(), 0);
  EXPECT_EQ(loop.recoveries, 0);
}

TEST(NavigatorLoop, ReplansAtMostEveryPeriodWhenTheMapChanges) {
  // The world has an opening at y 0.5 .. 1.5 that the first map does not show yet.
  sim::FloorPlan world_plan = MakeRoom(8, 4);
  AddWall(world_plan, 3.9, 0.0, 4.1, 0.5);
  AddWall(world_plan, 3.9, 1.5, 4.1, 2.8);
  sim::FloorPlan first_map = world_plan;
  AddWall(first_map, 3.9, 0.4, 4.1, 1.6);
  Loop loop(world_plan, sim::Pose2{1.0, 1.0, 0.0});
  loop.plan = first_map;
  loop.nav.SetMap(ToGrid(loop.plan), loop.now);
  const NavigatorOptions o;
  loop.nav.SetGoal(15, Pose2{7.0, 1.0, 0.0}, 0.0, loop.now);
  ASSERT_GT(MaxY(loop.nav.path()), 2.8);  // over the top
  const std::string first_plan = loop.nav.status().message;
  // The same map again and again (1 Hz) is no reason to replan.
  while (loop.seconds() < 3.0) loop.Tick();
  EXPECT_EQ(loop.nav.status().message, first_plan);
  // The mapper sees the opening. The path is still clear, but the period since the last plan is over: the
  // next Step replans, and takes the short way.
  loop.plan = world_plan;
  loop.nav.SetMap(ToGrid(loop.plan), loop.now);
  EXPECT_GT(MaxY(loop.nav.path()), 2.8);  // not blocked: no replan in SetMap
  loop.Tick();
  EXPECT_LT(MaxY(loop.nav.path()), 2.0) << loop.nav.status().message;
  EXPECT_NE(loop.nav.status().message.find("replanned on the updated map"), std::string::npos);
  const TimeNs replanned = loop.now - kStepNs;
  // Another change 0.5 s later (a box in a far corner): the next replan waits for the period.
  while (loop.now < replanned + SecondsToNs(0.5)) loop.Tick();
  AddWall(loop.plan, 7.5, 3.5, 8.0, 4.0);
  loop.nav.SetMap(ToGrid(loop.plan), loop.now);
  const std::string second_plan = loop.nav.status().message;
  double changed_at = -1;
  while (changed_at < 0 && loop.now < replanned + SecondsToNs(4.0)) {
    const TimeNs t = loop.now;
    loop.Tick();
    if (loop.nav.status().message != second_plan) changed_at = NsToSeconds(t - replanned);
  }
  EXPECT_NEAR(changed_at, o.replan_period_s, 1e-6) << loop.nav.status().message;
  ASSERT_TRUE(loop.RunUntilDone(60.0));
  EXPECT_EQ(loop.nav.status().state, NavState::kReached) << loop.nav.status().message;
  EXPECT_LT(loop.seconds(), 30.0);  // the short way: about 6 m
  EXPECT_EQ(loop.world.collisions(), 0);
}

TEST(NavigatorLoop, RecoversWhenStuckAndFailsStuckAfterTheLastRecovery) {
  // No depth camera: the robot drives into a box the map does not have and makes no progress.
  const sim::FloorPlan plan = MakeRoom(6, 2);
  NavigatorOptions o;
  o.stuck_timeout_s = 3.0;
  Loop loop(plan, sim::Pose2{0.8, 1.0, 0.0}, o);
  loop.use_depth = false;
  loop.world.AddObstacle(2.5, 1.0, 0.1, 1.0, 0.0);
  loop.nav.SetGoal(10, Pose2{5.0, 1.0, 0.0}, 0.0, loop.now);
  double backed_up = 0, front_x = 0;
  while (!loop.Done() && loop.seconds() < 60) {
    loop.Tick();
    const double x = loop.world.RobotPose().x;
    front_x = std::max(front_x, x);
    if (loop.nav.status().state == NavState::kRecovering) backed_up = std::max(backed_up, front_x - x);
  }
  EXPECT_EQ(loop.nav.status().state, NavState::kFailed);
  EXPECT_EQ(loop.nav.status().reason, FailReason::kStuck) << loop.nav.status().message;
  EXPECT_EQ(loop.recoveries, o.max_recoveries);
  EXPECT_GT(backed_up, 0.1);  // the recovery backs up (0.15 m)
  EXPECT_GT(loop.world.collisions(), 0);
}

TEST(NavigatorLoop, AGoalTimesOut) {
  // Held up by an unmapped box for ever (recoveries do not run out): the goal's time does.
  const sim::FloorPlan plan = MakeRoom(6, 2);
  NavigatorOptions o;
  o.max_recoveries = 100;
  o.goal_timeout_factor = 1.0;
  o.obstacle_memory_s = 0;  // with it, the box across the room makes the goal unreachable instead
  Loop loop(plan, sim::Pose2{0.8, 1.0, 0.0}, o);
  loop.world.AddObstacle(2.5, 1.0, 0.1, 1.0, 0.0);
  loop.nav.SetGoal(11, Pose2{5.0, 1.0, 0.0}, 0.0, loop.now);
  double length = 0;
  for (std::size_t i = 1; i < loop.nav.path().size(); ++i) {
    length += std::hypot(loop.nav.path()[i].first - loop.nav.path()[i - 1].first,
                         loop.nav.path()[i].second - loop.nav.path()[i - 1].second);
  }
  const double limit = length / o.max_speed_m_s + 20.0;  // about 34 s
  ASSERT_TRUE(loop.RunUntilDone(limit + 5));
  EXPECT_EQ(loop.nav.status().reason, FailReason::kTimeout) << loop.nav.status().message;
  EXPECT_NEAR(loop.seconds(), limit, 0.15);
  EXPECT_GT(loop.recoveries, 2);
  EXPECT_EQ(loop.world.collisions(), 0);
}

TEST(NavigatorLoop, CancelStopsAtOnce) {
  const sim::FloorPlan plan = MakeRoom(8, 3);
  Loop loop(plan, sim::Pose2{1.0, 1.5, 0.0});
  loop.nav.SetGoal(12, Pose2{7.0, 1.5, 0.0}, 0.0, loop.now);
  while (loop.seconds() < 3.0) loop.Tick();
  EXPECT_GT(loop.cmd.v, 0.1);
  loop.nav.Cancel(loop.now);
  loop.Tick();
  EXPECT_EQ(loop.nav.status().state, NavState::kCanceled);
  EXPECT_EQ(loop.cmd.v, 0.0);
  EXPECT_EQ(loop.nav.status().consecutive_failures, 0u);
  EXPECT_TRUE(loop.nav.path().empty());
}

TEST(NavigatorLoop, TheEstopStopsAtOnceLatchesAndRefusesGoalsAndTeleopUntilCleared) {
  const sim::FloorPlan plan = MakeRoom(8, 3);
  Loop loop(plan, sim::Pose2{1.0, 1.5, 0.0});
  loop.nav.SetGoal(12, Pose2{7.0, 1.5, 0.0}, 0.0, loop.now);
  while (loop.seconds() < 3.0) loop.Tick();
  ASSERT_GT(loop.cmd.v, 0.1);
  loop.nav.Estop("test");
  loop.Tick();
  EXPECT_EQ(loop.cmd.v, 0.0);  // no deceleration ramp
  EXPECT_EQ(loop.cmd.w, 0.0);
  EXPECT_EQ(loop.nav.status().state, NavState::kCanceled);
  EXPECT_TRUE(loop.nav.status().estop);
  EXPECT_NE(loop.nav.status().message.find("e-stop latched (test), canceled goal 12"), std::string::npos)
      << loop.nav.status().message;
  // Latched: a new goal fails, teleop is refused, nothing moves for as long as it lasts.
  loop.nav.SetGoal(13, Pose2{7.0, 1.5, 0.0}, 0.0, loop.now);
  EXPECT_EQ(loop.nav.status().state, NavState::kFailed);
  EXPECT_EQ(loop.nav.status().reason, FailReason::kEstop);
  EXPECT_FALSE(loop.nav.Teleop(Command{0.2, 0.0}, loop.now));
  const double x = loop.world.RobotPose().x;
  for (int i = 0; i < 60; ++i) {
    loop.Tick();
    EXPECT_EQ(loop.cmd.v, 0.0);
  }
  EXPECT_NEAR(loop.world.RobotPose().x, x, 0.05);  // what the body still rolled after the stop
  loop.nav.ClearEstop("test");
  EXPECT_FALSE(loop.nav.status().estop);
  loop.nav.SetGoal(14, Pose2{7.0, 1.5, 0.0}, 0.0, loop.now);
  EXPECT_TRUE(loop.RunUntilDone(60));
  EXPECT_EQ(loop.nav.status().state, NavState::kReached) << loop.nav.status().message;
}

TEST(NavigatorLoop, TeleopDrivesWithinTheLimitsStopsForObstaclesAndWhenTheStreamEnds) {
  const sim::FloorPlan plan = MakeRoom(6, 2);
  Loop loop(plan, sim::Pose2{1.0, 1.0, 0.0});
  loop.nav.SetGoal(5, Pose2{5.0, 1.0, 0.0}, 0.0, loop.now);
  loop.Tick();
  // Teleop takes over from the goal; far above the limits it is clamped, and ramps with the acceleration.
  ASSERT_TRUE(loop.nav.Teleop(Command{5.0, 0.0}, loop.now));
  EXPECT_EQ(loop.nav.status().state, NavState::kCanceled);
  EXPECT_TRUE(loop.nav.status().teleop);
  const NavigatorOptions o;
  double min_gap = 1e9, max_dv = 0, prev_v = 0;
  for (int i = 0; i < 400; ++i) {  // 20 s towards the wall at x = 6 (its face at about 5.95)
    loop.nav.Teleop(Command{5.0, 0.0}, loop.now);
    loop.Tick();
    EXPECT_LE(loop.cmd.v, o.max_speed_m_s + 1e-9);
    if (loop.cmd.v > prev_v) max_dv = std::max(max_dv, loop.cmd.v - prev_v);  // speeding up; stops are immediate
    prev_v = loop.cmd.v;
    min_gap = std::min(min_gap, 5.95 - (loop.world.RobotPose().x + o.costmap.robot_radius_m));
  }
  EXPECT_GT(loop.world.RobotPose().x, 4.5);  // it drove ...
  EXPECT_GT(min_gap, 0.1);                   // ... and the reactive stop held it before the wall
  EXPECT_EQ(loop.world.collisions(), 0);
  EXPECT_LE(max_dv, o.max_accel_m_s2 * kDt + 1e-9);
  EXPECT_NE(loop.nav.status().message.find("held"), std::string::npos) << loop.nav.status().message;
  // Turning on the spot is not held; backwards is allowed, at half the speed.
  loop.nav.Teleop(Command{0.0, 5.0}, loop.now);
  loop.Tick();
  EXPECT_EQ(loop.cmd.w, o.max_turn_rad_s);
  for (int i = 0; i < 40; ++i) {
    loop.nav.Teleop(Command{-1.0, 0.0}, loop.now);
    loop.Tick();
  }
  EXPECT_NEAR(loop.cmd.v, -0.5 * o.max_speed_m_s, 1e-9);
  // The stream ends: stopped after teleop_timeout_s.
  int ticks = 0;
  while (loop.cmd.v != 0.0 && ticks < 100) {
    loop.Tick();
    ++ticks;
  }
  EXPECT_LE(ticks * kDt, o.teleop_timeout_s + kDt + 1e-9);
  EXPECT_FALSE(loop.nav.status().teleop);
  EXPECT_NE(loop.nav.status().message.find("teleop stopped"), std::string::npos);
  // A goal after teleop is followed as usual.
  loop.nav.SetGoal(6, Pose2{2.0, 1.0, 0.0}, 0.0, loop.now);
  EXPECT_TRUE(loop.RunUntilDone(60));
  EXPECT_EQ(loop.nav.status().state, NavState::kReached) << loop.nav.status().message;
}

// --- Without the simulator. ---------------------------------------------------------------------------

// 10 m x 10 m of free space around the origin at 5 cm (cell centres at odd multiples of 2.5 cm).
grid::OccupancyGrid OpenGrid() {
  grid::OccupancyGrid g;
  g.width = g.height = 200;
  g.origin_x = g.origin_y = -5.0;
  g.data.assign(200 * 200, 0);
  return g;
}

TEST(PurePursuit, SteersTowardsTheLookaheadPointAndTurnsOnTheSpotForAGoalBehind) {
  const NavigatorOptions o;
  const Pose2 at{0.025, 0.025, 0.0};  // a cell centre: the path starts exactly here
  auto first_command = [&](double gx, double gy) {
    Navigator nav(o);
    nav.SetMap(OpenGrid(), 0);
    nav.SetPose(at, 0);
    nav.SetGoal(1, Pose2{gx, gy, 0.0}, 0.0, 0);
    EXPECT_EQ(nav.status().state, NavState::kFollowing) << nav.status().message;
    EXPECT_EQ(nav.path().size(), 2u);  // straight to the goal in free space
    return nav.Step(0);
  };
  // Left: the lookahead point 0.35 m along (2, 1) / sqrt(5), k = 2 y / L^2.
  const Command left = first_command(2.025, 1.025);
  const double k = 2.0 * 0.35 / std::sqrt(5.0) / (0.35 * 0.35);
  EXPECT_GT(left.v, 0.0);
  EXPECT_LE(left.v, o.max_accel_m_s2 * 0.05 + 1e-12);  // from rest: one step of acceleration
  EXPECT_GT(left.w, 0.0);
  EXPECT_NEAR(left.w / left.v, k, 1e-6);
  const Command right = first_command(2.025, -0.975);
  EXPECT_GT(right.v, 0.0);
  EXPECT_LT(right.w, 0.0);
  EXPECT_NEAR(right.w / right.v, -k, 1e-6);
  // Behind (heading error above rotate_in_place_rad): turn on the spot, the short way (left here).
  const Command behind = first_command(-2.0, 0.3);
  EXPECT_EQ(behind.v, 0.0);
  EXPECT_GT(behind.w, 0.0);
  EXPECT_LE(behind.w, o.max_turn_rad_s);
  const Command behind_right = first_command(-2.0, -0.3);
  EXPECT_EQ(behind_right.v, 0.0);
  EXPECT_LT(behind_right.w, 0.0);
}

TEST(PurePursuit, TurnsUntilAlignedThenDrivesAndKeepsTheLimits) {
  // A kinematic unicycle, no simulator: from facing away to driving towards the goal.
  const NavigatorOptions o;
  Navigator nav(o);
  nav.SetMap(OpenGrid(), 0);
  Pose2 p{0.025, 0.025, M_PI};
  nav.SetPose(p, 0);
  nav.SetGoal(1, Pose2{3.0, 0.5, 0.0}, 0.0, 0);
  bool turned_first = true, drove = false;
  double last_v = 0;
  for (int i = 0; i < 400 && nav.status().state == NavState::kFollowing; ++i) {
    const TimeNs t = i * kStepNs;
    nav.SetPose(p, t);
    nav.Heartbeat(t);
    const Command c = nav.Step(t);
    ASSERT_LE(std::abs(c.v), o.max_speed_m_s + 1e-12);
    ASSERT_LE(std::abs(c.w), o.max_turn_rad_s + 1e-12);
    if (nav.status().state == NavState::kFollowing) {
      ASSERT_LE(std::abs(c.v - last_v), o.max_accel_m_s2 * kDt + 1e-12);
    }
    if (c.v > 0 && !drove) {
      drove = true;
      turned_first =
          std::abs(pose_graph::WrapAngle(std::atan2(0.5 - p.y, 3.0 - p.x) - p.theta)) < o.rotate_in_place_rad;
    }
    last_v = c.v;
    p.x += c.v * kDt * std::cos(p.theta);
    p.y += c.v * kDt * std::sin(p.theta);
    p.theta = pose_graph::WrapAngle(p.theta + c.w * kDt);
  }
  EXPECT_TRUE(drove);
  EXPECT_TRUE(turned_first);
  EXPECT_EQ(nav.status().state, NavState::kReached) << nav.status().message;
  EXPECT_LE(std::hypot(p.x - 3.0, p.y - 0.5), o.goal_tolerance_m);
}

TEST(Navigator, WaitsForAMapAndAPoseThenFails) {
  const NavigatorOptions o;
  {
    Navigator nav(o);
    nav.SetPose(Pose2{}, 0);
    nav.SetGoal(2, Pose2{1, 0, 0}, 0, 0);
    EXPECT_EQ(nav.status().state, NavState::kFollowing);
    TimeNs t = 0;
    for (; t <= SecondsToNs(5.2) && nav.status().state == NavState::kFollowing; t += kStepNs) {
      nav.SetPose(Pose2{}, t);
      nav.Heartbeat(t);
      const Command c = nav.Step(t);
      EXPECT_EQ(c.v, 0.0);
      EXPECT_EQ(c.w, 0.0);
    }
    EXPECT_EQ(nav.status().reason, FailReason::kNoMap) << nav.status().message;
    EXPECT_GT(NsToSeconds(t), 5.0);
  }
  {
    Navigator nav(o);
    nav.SetMap(OpenGrid(), 0);
    nav.SetGoal(3, Pose2{1, 0, 0}, 0, 0);
    for (TimeNs t = 0; t <= SecondsToNs(5.2) && nav.status().state == NavState::kFollowing; t += kStepNs) {
      nav.Heartbeat(t);
      EXPECT_EQ(nav.Step(t).v, 0.0);
    }
    EXPECT_EQ(nav.status().reason, FailReason::kNoPose) << nav.status().message;
  }
  {
    // A map and a pose in time: the goal goes ahead.
    Navigator nav(o);
    nav.SetGoal(4, Pose2{1, 0, 0}, 0, 0);
    nav.SetMap(OpenGrid(), SecondsToNs(1));
    nav.SetPose(Pose2{}, SecondsToNs(2));
    nav.Heartbeat(SecondsToNs(2));
    nav.Step(SecondsToNs(2));
    EXPECT_EQ(nav.status().state, NavState::kFollowing) << nav.status().message;
    EXPECT_FALSE(nav.path().empty());
  }
}

TEST(Navigator, TheCurrentGoalSentAgainIsAHeartbeatNotARestart) {
  const NavigatorOptions o;
  Navigator nav(o);
  nav.SetMap(OpenGrid(), 0);
  nav.SetPose(Pose2{0.025, 0.025, 0.0}, 0);
  nav.SetGoal(20, Pose2{3.0, 0.0, 0.0}, 0.0, 0);
  const std::string planned = nav.status().message;
  TimeNs t = 0;
  const Pose2 moved{0.525, 0.025, 0.0};  // where the robot is by the time the goal comes again
  for (; t < SecondsToNs(2.0); t += kStepNs) {
    nav.SetPose(t < SecondsToNs(1.0) ? Pose2{0.025, 0.025, 0.0} : moved, t);
    nav.Step(t);
  }
  nav.SetGoal(20, Pose2{3.0, 0.0, 0.0}, 0.0, t);  // redelivered at t = 2 s
  EXPECT_EQ(nav.status().message, planned);       // not restarted (that would plan from (0.53, 0.03))
  // No Heartbeat() at all: the redelivery at 2 s keeps the goal alive until 5 s.
  for (; t <= SecondsToNs(4.9); t += kStepNs) {
    nav.SetPose(moved, t);
    nav.Step(t);
  }
  EXPECT_EQ(nav.status().state, NavState::kFollowing) << nav.status().message;
  for (; t <= SecondsToNs(5.2); t += kStepNs) {
    nav.SetPose(moved, t);
    nav.Step(t);
  }
  EXPECT_EQ(nav.status().reason, FailReason::kSourceSilent) << nav.status().message;
  // A different target under the same id is a new goal.
  nav.SetGoal(20, Pose2{0.0, 3.0, 0.0}, 0.0, t);
  EXPECT_EQ(nav.status().state, NavState::kFollowing);
  EXPECT_GT(MaxY(nav.path()), 2.9);
}

TEST(NavigatorOptions, SchemaRejectsOutOfRangeValues) {
  const auto& schema = NavigatorOptions::Schema();
  EXPECT_THROW(schema.Load(YAML::Load("max_speed_m_s: 5"), "navigator.yaml"), common::InputError);
  EXPECT_THROW(schema.Load(YAML::Load("max_recoveries: -1"), "navigator.yaml"), common::InputError);
  EXPECT_THROW(schema.Load(YAML::Load("costmap: {robot_radius_m: 0}"), "navigator.yaml"), common::InputError);
  EXPECT_THROW(schema.Load(YAML::Load("costmap: {free_percent: 90}"), "navigator.yaml"), common::InputError);
  EXPECT_THROW(schema.Load(YAML::Load("lookahed_m: 0.3"), "navigator.yaml"), common::InputError);
  try {
    schema.Load(YAML::Load("heartbeat_timeout_s: 0"), "navigator.yaml");
    ADD_FAILURE() << "no error";
  } catch (const common::InputError& e) {
    EXPECT_EQ(e.file(), "navigator.yaml");
    EXPECT_EQ(e.key(), "heartbeat_timeout_s");
  }
  const NavigatorOptions o =
      schema.Load(YAML::Load("max_speed_m_s: 0.4\ncostmap: {safety_margin_m: 0.1}"), "navigator.yaml");
  EXPECT_DOUBLE_EQ(o.max_speed_m_s, 0.4);
  EXPECT_DOUBLE_EQ(o.costmap.safety_margin_m, 0.1);
  EXPECT_DOUBLE_EQ(o.lookahead_m, 0.35);                     // absent keys keep their defaults
  EXPECT_EQ(NavigatorOptions::Schema().Keys().size(), 20u);  // costmap + 19
}

TEST(Navigator, NamesStatesAndReasons) {
  EXPECT_STREQ(ToString(NavState::kRecovering), "recovering");
  EXPECT_STREQ(ToString(FailReason::kSourceSilent), "source_silent");
  EXPECT_STREQ(ToString(FailReason::kNoMap), "no_map");
  EXPECT_STREQ(ToString(FailReason::kEstop), "estop");
}

TEST(TeleopKeys, MotionKeysSetAVelocityThatStaysSpeedKeysScaleItAndTheRestAreActions) {
  TeleopKeys k(0.2, 0.8);
  EXPECT_EQ(k.Press('w'), TeleopKeys::Action::kMove);
  EXPECT_EQ(k.command().v, 0.2);
  EXPECT_EQ(k.command().w, 0.0);
  EXPECT_EQ(k.Press('z'), TeleopKeys::Action::kNone);  // unknown: the motion stays
  EXPECT_EQ(k.command().v, 0.2);
  EXPECT_EQ(k.Press('q'), TeleopKeys::Action::kMove);
  EXPECT_EQ(k.command().v, 0.2);
  EXPECT_EQ(k.command().w, 0.8);
  k.Press('d');
  EXPECT_EQ(k.command().v, 0.0);
  EXPECT_EQ(k.command().w, -0.8);
  k.Press('x');
  EXPECT_EQ(k.command().v, -0.2);
  EXPECT_EQ(k.Press('+'), TeleopKeys::Action::kSpeed);
  EXPECT_NEAR(k.command().v, -0.22, 1e-12);  // the new speed applies to the current motion
  EXPECT_NEAR(k.turn(), 0.88, 1e-12);
  EXPECT_EQ(k.Press(' '), TeleopKeys::Action::kStop);
  EXPECT_EQ(k.command().v, 0.0);
  EXPECT_EQ(k.command().w, 0.0);
  k.Press('e');
  EXPECT_EQ(k.Press('!'), TeleopKeys::Action::kEstop);
  EXPECT_EQ(k.command().v, 0.0);
  k.Press('w');
  EXPECT_EQ(k.Press('\x03'), TeleopKeys::Action::kQuit);
  EXPECT_EQ(k.command().v, 0.0);
  EXPECT_EQ(k.Press('\x04'), TeleopKeys::Action::kQuit);
  EXPECT_NE(TeleopKeys::Help().find("e-stop"), std::string::npos);
}

}  // namespace
}  // namespace ralc::navigator
