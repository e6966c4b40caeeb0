// WFD against the definition, clustering, each term of the cost, unreachable and blacklisted frontiers,
// the region restriction and the explicit "no frontier" outcomes.
#include "components/frontier_planner/core/frontier_planner.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>

namespace ralc::frontier {
namespace {

using grid::OccupancyGrid;

// The proposal's target, by value; a proposal without one fails the test (an exception gtest reports)
// rather than dereferencing null.
Frontier Target(const Proposal& p) {
  const Frontier* t = p.target();
  if (t == nullptr) throw std::runtime_error("no target: " + p.reason);
  return *t;
}

// w x h cells at 5 cm, all unknown, with a known free rectangle [c0, c1) x [r0, r1) walled on its border
// (the walls are left out on the sides listed open: those border the unknown).
OccupancyGrid Grid(int w, int h) {
  OccupancyGrid g;
  g.width = w;
  g.height = h;
  g.data.assign(static_cast<std::size_t>(w) * h, -1);
  return g;
}
void Fill(OccupancyGrid& g, int c0, int r0, int c1, int r1, std::int8_t v) {
  for (int r = r0; r < r1; ++r)
    for (int c = c0; c < c1; ++c) g.data[g.Index(c, r)] = v;
}
// A known room [c0, c1) x [r0, r1) with walls all around, free inside.
void Room(OccupancyGrid& g, int c0, int r0, int c1, int r1) {
  Fill(g, c0, r0, c1, r1, 100);
  Fill(g, c0 + 1, r0 + 1, c1 - 1, r1 - 1, 0);
}

FrontierOptions Options() {
  FrontierOptions o;
  o.costmap.clearance_cost = 0;  // path length = geometry, for exact checks
  return o;
}

TEST(Wfd, FindsExactlyTheFreeCellsNextToUnknownThatTheRobotCanSee) {
  OccupancyGrid g = Grid(100, 60);
  Room(g, 0, 0, 60, 60);
  Fill(g, 59, 20, 60, 40, 0);  // an opening in the east wall onto unknown space
  Room(g, 70, 0, 100, 30);     // a separate known room, with an opening to unknown,
  Fill(g, 70, 10, 71, 20, 0);  // not connected to the robot's free space
  const grid::Costmap m(g, Options().costmap);
  const auto frontiers = DetectFrontiers(m, g.Index(20, 30));
  ASSERT_EQ(frontiers.size(), 1u);
  std::set<int> found(frontiers[0].begin(), frontiers[0].end());
  // By the definition: free with an unknown 4-neighbour, in the robot's room.
  std::set<int> expected;
  for (int r = 0; r < 60; ++r)
    for (int c = 0; c < 60; ++c) {
      const int k = g.Index(c, r);
      if (g.data[k] != 0) continue;
      bool unknown = false;
      for (const auto& [dc, dr] : {std::pair{1, 0}, std::pair{-1, 0}, std::pair{0, 1}, std::pair{0, -1}})
        unknown |= g.InBounds(c + dc, r + dr) && g.data[g.Index(c + dc, r + dr)] < 0;
      if (unknown) expected.insert(k);
    }
  EXPECT_EQ(found, expected);
  EXPECT_EQ(found.size(), 20u);
  EXPECT_TRUE(DetectFrontiers(m, g.Index(0, 0)).empty()) << "a start in a wall";
}

TEST(Wfd, NeitherAWallsFringeNorTheInsideOfFurnitureIsAFrontier) {
  OccupancyGrid g = Grid(140, 80);
  Room(g, 0, 0, 120, 80);
  // Furniture: a 0.6 x 1.0 m block (120 cells inside) whose faces the camera did not close: its inside
  // unknown, two free cells carved into its top face.
  Fill(g, 20, 20, 32, 40, 100);
  Fill(g, 21, 21, 31, 39, 0);
  Fill(g, 21, 21, 31, 39, -1);
  Fill(g, 24, 39, 26, 40, 0);
  // A wall's fringe: cells along the south wall seen too little to classify (rays grazing it).
  Fill(g, 40, 1, 70, 2, 40);
  // An opening in the east wall onto the unknown, seen as a band of unclassified cells (the end of the
  // camera's range): the fringe of the map.
  Fill(g, 119, 30, 120, 50, 40);
  // A 2 x 1.5 m unexplored area enclosed by walls, seen through a gap: larger than any furniture.
  Fill(g, 80, 55, 120, 80, 100);
  Fill(g, 81, 56, 119, 79, -1);
  Fill(g, 95, 55, 99, 56, 0);
  const grid::Costmap m(g, Options().costmap);
  std::set<int> found;
  for (const auto& f : DetectFrontiers(m, g.Index(60, 40), SmallUnknownPockets(m, Options().max_pocket_m2))) {
    found.insert(f.begin(), f.end());
  }
  auto any_in = [&](int c0, int r0, int c1, int r1) {
    for (int r = r0; r < r1; ++r)
      for (int c = c0; c < c1; ++c)
        if (found.count(g.Index(c, r))) return true;
    return false;
  };
  EXPECT_FALSE(any_in(19, 19, 33, 41)) << "the furniture";
  EXPECT_FALSE(any_in(39, 1, 71, 3)) << "the wall's fringe";
  EXPECT_TRUE(any_in(118, 32, 119, 48)) << "the band at the opening";
  EXPECT_TRUE(any_in(94, 54, 100, 56)) << "the gap into the enclosed area";
  // Without the pocket rule the furniture's carved face is a frontier.
  std::set<int> all;
  for (const auto& f : DetectFrontiers(m, g.Index(60, 40))) all.insert(f.begin(), f.end());
  EXPECT_TRUE(all.count(g.Index(24, 39)) || all.count(g.Index(25, 39)));
}

TEST(FrontierPlanner, CutsLongFrontiersAndRanksByPathLength) {
  // A 5 x 8 m room open along its whole north side (8 m of frontier) and a small opening west.
  OccupancyGrid g = Grid(200, 140);
  Room(g, 20, 0, 180, 100);
  Fill(g, 21, 99, 179, 100, 0);  // north side open
  const Pose2 robot{g.CellX(160), g.CellY(80), M_PI / 2};
  FrontierPlanner planner(Options());
  const Proposal p = planner.Plan(g, robot);
  ASSERT_EQ(p.outcome, Outcome::kTarget) << p.reason;
  // 7.9 m cut into clusters of at most 2 m: 4.
  EXPECT_EQ(p.frontiers.size(), 4u);
  for (const auto& f : p.frontiers) {
    double lo = 1e9, hi = -1e9;
    for (const int c : f.cells) lo = std::min(lo, g.CellX(c % g.width)), hi = std::max(hi, g.CellX(c % g.width));
    EXPECT_LE(hi - lo, 2.0 + 1e-9);
    EXPECT_TRUE(f.reachable) << f.reason;
  }
  // The nearest cluster (north-east, above the robot) wins; C_L is the A* path length to its target.
  const Frontier best = Target(p);
  EXPECT_GT(best.centroid_x, g.CellX(130));
  const grid::Costmap m(g, Options().costmap);
  const auto path =
      grid::AStar(m, m.NearestTraversable(m.CellAt(robot.x, robot.y), 0.5), m.CellAt(best.target_x, best.target_y));
  ASSERT_TRUE(path);
  EXPECT_NEAR(best.path_length_m, path->length_m, 1e-4);
  EXPECT_NEAR(best.cost, best.path_length_m + 0.5 * best.turn_rad - 0.02 * best.gain, 1e-9);
  EXPECT_NE(p.reason.find("target"), std::string::npos);
}

// Two equal frontiers, west and east of the robot at the same distance.
OccupancyGrid TwoDoors() {
  OccupancyGrid g = Grid(160, 60);
  Room(g, 20, 0, 140, 60);
  Fill(g, 20, 20, 21, 40, 0);    // west door
  Fill(g, 139, 20, 140, 40, 0);  // east door
  return g;
}

TEST(FrontierPlanner, TheTurnTermPrefersTheFrontierAhead) {
  const OccupancyGrid g = TwoDoors();
  FrontierOptions o = Options();
  o.beta_angle = 1.0;
  for (const double yaw : {0.0, M_PI}) {
    FrontierPlanner planner(o);
    const Proposal p = planner.Plan(g, Pose2{g.CellX(80), g.CellY(30), yaw});
    ASSERT_EQ(p.outcome, Outcome::kTarget) << p.reason;
    const Frontier f = Target(p);
    EXPECT_EQ(f.target_x > g.CellX(80), yaw == 0.0) << "yaw " << yaw;
    EXPECT_LT(f.turn_rad, 0.3);
    for (const auto& other : p.frontiers) {
      if (&other != p.target()) {
        EXPECT_GT(other.turn_rad, 2.8);
      }
    }
  }
}

TEST(FrontierPlanner, TheSwitchTermKeepsThePreviousTarget) {
  const OccupancyGrid g = TwoDoors();
  FrontierOptions o = Options();
  o.beta_angle = 0;
  FrontierPlanner planner(o);
  // The robot slightly west: the west door is nearer and chosen.
  const Proposal first = planner.Plan(g, Pose2{g.CellX(78), g.CellY(30), 0});
  ASSERT_EQ(first.outcome, Outcome::kTarget);
  EXPECT_LT(Target(first).target_x, g.CellX(78));
  EXPECT_EQ(Target(first).switch_cost, 0.0);  // no previous target yet
  // Now slightly east: nearer to the east door by 0.2 m, but switching costs 1 m: the west door stays.
  const Proposal second = planner.Plan(g, Pose2{g.CellX(82), g.CellY(30), 0});
  ASSERT_EQ(second.outcome, Outcome::kTarget);
  EXPECT_LT(Target(second).target_x, g.CellX(80));
  EXPECT_EQ(Target(second).switch_cost, 0.0);
  for (const auto& f : second.frontiers) {
    if (f.target_x > g.CellX(80)) {
      EXPECT_EQ(f.switch_cost, 1.0);
    }
  }
  // Without the switch cost the east door wins.
  o.beta_switch = 0;
  FrontierPlanner fickle(o);
  fickle.Plan(g, Pose2{g.CellX(78), g.CellY(30), 0});
  EXPECT_GT(Target(fickle.Plan(g, Pose2{g.CellX(82), g.CellY(30), 0})).target_x, g.CellX(80));
}

TEST(FrontierPlanner, TheGainTermPrefersTheBiggerFrontier) {
  OccupancyGrid g = TwoDoors();
  Fill(g, 139, 5, 140, 55, 0);  // the east door is 2.5 m wide now, the west one 1 m
  FrontierOptions o = Options();
  o.max_cluster_extent_m = 10;
  FrontierPlanner near_first(o);
  // The robot 1 m nearer to the west door: path length decides with a small gain weight...
  o.beta_gain = 0.0;
  EXPECT_LT(Target(FrontierPlanner(o).Plan(g, Pose2{g.CellX(60), g.CellY(30), 0})).target_x, g.CellX(80));
  // ... the 30 extra cells outweigh the 1 m with beta_gain = 0.05 m/cell.
  o.beta_gain = 0.05;
  EXPECT_GT(Target(FrontierPlanner(o).Plan(g, Pose2{g.CellX(60), g.CellY(30), 0})).target_x, g.CellX(80));
}

TEST(FrontierPlanner, UnreachableFrontiersAreNamedAndBlacklistedAfterSomeCycles) {
  // The only frontier lies behind a gap of 0.2 m (too narrow for the robot's 0.44 m disc).
  OccupancyGrid g = Grid(180, 60);
  Room(g, 0, 0, 80, 60);
  Room(g, 79, 0, 160, 60);
  Fill(g, 79, 28, 80, 32, 0);    // the narrow gap between the rooms
  Fill(g, 159, 20, 160, 40, 0);  // the far room's door onto unknown
  FrontierOptions o = Options();
  o.unreachable_cycles = 2;
  FrontierPlanner planner(o);
  const Pose2 robot{g.CellX(40), g.CellY(30), 0};
  const Proposal p = planner.Plan(g, robot);
  EXPECT_EQ(p.outcome, Outcome::kNoReachableFrontier) << p.reason;
  ASSERT_FALSE(p.frontiers.empty());
  EXPECT_FALSE(p.frontiers[0].reachable);
  EXPECT_NE(p.frontiers[0].reason.find("unreachable"), std::string::npos) << p.frontiers[0].reason;
  EXPECT_TRUE(planner.blacklist().empty());
  planner.Plan(g, robot);
  ASSERT_EQ(planner.blacklist().size(), 1u);
  EXPECT_NE(planner.blacklist()[0].reason.find("2 cycles"), std::string::npos) << planner.blacklist()[0].reason;
  planner.Plan(g, robot);
  EXPECT_EQ(planner.blacklist().size(), 1u) << "listed once";
}

TEST(FrontierPlanner, AFailedTargetIsNotProposedAgain) {
  const OccupancyGrid g = TwoDoors();
  FrontierPlanner planner(Options());
  const Pose2 robot{g.CellX(78), g.CellY(30), 0};
  const Proposal p = planner.Plan(g, robot);
  ASSERT_EQ(p.outcome, Outcome::kTarget);
  const double x = Target(p).target_x, y = Target(p).target_y;
  planner.ReportFailure(x, y, "navigation: blocked");
  const Proposal q = planner.Plan(g, robot);
  ASSERT_EQ(q.outcome, Outcome::kTarget);
  ASSERT_NE(q.target(), nullptr);
  EXPECT_GT(std::hypot(Target(q).target_x - x, Target(q).target_y - y), 2.0);
  bool named = false;
  for (const auto& f : q.frontiers) named |= f.reason.find("navigation: blocked") != std::string::npos;
  EXPECT_TRUE(named);
  // Both failed once: nothing else is left, so the cheaper one is tried again...
  planner.ReportFailure(Target(q).target_x, Target(q).target_y, "navigation: timeout");
  const Proposal again = planner.Plan(g, robot);
  ASSERT_EQ(again.outcome, Outcome::kTarget);
  EXPECT_NE(again.reason.find("tried again"), std::string::npos) << again.reason;
  // ... until every place failed max_failures (3) times.
  for (int k = 0; k < 2; ++k) {
    planner.ReportFailure(x, y, "navigation: blocked");
    planner.ReportFailure(Target(q).target_x, Target(q).target_y, "navigation: timeout");
  }
  EXPECT_EQ(planner.blacklist().size(), 2u);
  EXPECT_EQ(planner.blacklist()[0].failures, 3);
  const Proposal none = planner.Plan(g, robot);
  EXPECT_EQ(none.outcome, Outcome::kNoReachableFrontier);
  EXPECT_NE(none.frontiers[0].reason.find("3 failures"), std::string::npos) << none.frontiers[0].reason;
}

TEST(FrontierPlanner, APlaceReachedAndStillAFrontierIsNeverTriedAgain) {
  const OccupancyGrid g = TwoDoors();
  FrontierPlanner planner(Options());
  const Pose2 robot{g.CellX(78), g.CellY(30), 0};
  const Proposal p = planner.Plan(g, robot);
  ASSERT_EQ(p.outcome, Outcome::kTarget);
  const double x = Target(p).target_x, y = Target(p).target_y;
  planner.ReportFailure(x, y, "reached, and still a frontier", /*for_good=*/true);
  ASSERT_EQ(planner.blacklist().size(), 1u);
  EXPECT_EQ(planner.blacklist()[0].failures, Options().max_failures);
  const Proposal q = planner.Plan(g, robot);
  ASSERT_EQ(q.outcome, Outcome::kTarget);
  EXPECT_GT(std::hypot(Target(q).target_x - x, Target(q).target_y - y), 2.0);
  // The other door failed once (soft): it is tried again, the first one is not.
  planner.ReportFailure(Target(q).target_x, Target(q).target_y, "navigation: timeout");
  const Proposal again = planner.Plan(g, robot);
  ASSERT_EQ(again.outcome, Outcome::kTarget);
  EXPECT_NEAR(Target(again).target_x, Target(q).target_x, 1e-9) << again.reason;
}

TEST(FrontierPlanner, KeepsTheTargetWhileItsFrontierFlickersOutOfAFewMaps) {
  // The robot heads for the east door; a map update loses that frontier (its cells now look classified):
  // the west door, 4 m the other way, must not take over at once.
  const OccupancyGrid g = TwoDoors();
  OccupancyGrid flicker = g;
  Fill(flicker, 140, 18, 160, 42, 0);  // beyond the east door: known free, walled off from the unknown
  Fill(flicker, 140, 17, 160, 18, 100);
  Fill(flicker, 140, 42, 160, 43, 100);
  Fill(flicker, 159, 18, 160, 42, 100);
  FrontierOptions o = Options();
  FrontierPlanner planner(o);
  const Pose2 robot{g.CellX(100), g.CellY(30), 0};
  const Proposal p = planner.Plan(g, robot);
  ASSERT_EQ(p.outcome, Outcome::kTarget);
  const double ex = Target(p).target_x;
  ASSERT_GT(ex, g.CellX(120)) << p.reason;  // the east door, nearer
  for (int k = 1; k <= o.target_persistence_cycles; ++k) {
    const Proposal q = planner.Plan(flicker, robot);
    ASSERT_EQ(q.outcome, Outcome::kTarget) << q.reason;
    EXPECT_NEAR(Target(q).target_x, ex, 1e-9) << q.reason;
    EXPECT_NE(q.reason.find("kept"), std::string::npos) << q.reason;
  }
  // Missing for longer: gone. The west door.
  const Proposal west = planner.Plan(flicker, robot);
  ASSERT_EQ(west.outcome, Outcome::kTarget);
  EXPECT_LT(Target(west).target_x, g.CellX(40)) << west.reason;
  // Back after a single missing cycle: the count starts again.
  FrontierPlanner again(o);
  again.Plan(g, robot);
  again.Plan(flicker, robot);
  again.Plan(g, robot);
  for (int k = 1; k <= o.target_persistence_cycles; ++k) {
    EXPECT_NEAR(Target(again.Plan(flicker, robot)).target_x, ex, 1e-9);
  }
}

TEST(FrontierPlanner, ExcludedRectanglesDropTheirFrontiersAndTheKeptTargetAtOnce) {
  // The east door was the target; then the east side becomes a completed region (excluded): its frontier
  // is gone for good, so the west door is proposed at once, not the old target kept for a few cycles.
  const OccupancyGrid g = TwoDoors();
  FrontierPlanner planner(Options());
  const Pose2 robot{g.CellX(100), g.CellY(30), 0};
  const Proposal p = planner.Plan(g, robot);
  ASSERT_EQ(p.outcome, Outcome::kTarget);
  ASSERT_GT(Target(p).target_x, g.CellX(120)) << p.reason;
  const Rect completed{g.CellX(110), -100, 100, 100};
  const Proposal q = planner.Plan(g, robot, std::nullopt, {completed});
  ASSERT_EQ(q.outcome, Outcome::kTarget) << q.reason;
  EXPECT_LT(Target(q).target_x, g.CellX(40)) << q.reason;
  EXPECT_EQ(q.reason.find("kept"), std::string::npos) << q.reason;
  for (const Frontier& f : q.frontiers) {
    for (const int c : f.cells) EXPECT_FALSE(completed.Contains(g.CellX(c % g.width), g.CellY(c / g.width)));
  }
}

TEST(FrontierPlanner, ARegionKeepsOnlyItsFrontiersAndSaysWhenItHasNone) {
  const OccupancyGrid g = TwoDoors();
  FrontierPlanner planner(Options());
  const Pose2 robot{g.CellX(60), g.CellY(30), 0};  // nearer the west door
  const Rect east{g.CellX(100), 0, 100, 100};
  const Proposal p = planner.Plan(g, robot, east);
  ASSERT_EQ(p.outcome, Outcome::kTarget);
  EXPECT_GT(Target(p).target_x, g.CellX(100));
  EXPECT_EQ(p.frontiers.size(), 1u);
  const Rect middle{g.CellX(50), 0, g.CellX(110), 100};
  const Proposal none = planner.Plan(g, robot, middle);
  EXPECT_EQ(none.outcome, Outcome::kNoFrontier);
  EXPECT_NE(none.reason.find("in the region"), std::string::npos) << none.reason;
}

TEST(FrontierPlanner, ExplicitOutcomesWithoutATarget) {
  FrontierPlanner planner(Options());
  EXPECT_EQ(planner.Plan(OccupancyGrid{}, Pose2{}).outcome, Outcome::kNoMap);
  OccupancyGrid closed = Grid(60, 60);
  Room(closed, 0, 0, 60, 60);
  const Proposal p = planner.Plan(closed, Pose2{closed.CellX(30), closed.CellY(30), 0});
  EXPECT_EQ(p.outcome, Outcome::kNoFrontier) << p.reason;
  EXPECT_EQ(planner.Plan(closed, Pose2{10.0, 10.0, 0}).outcome, Outcome::kRobotNotInMap);
}

}  // namespace
}  // namespace ralc::frontier
