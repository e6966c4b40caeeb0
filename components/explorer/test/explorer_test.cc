// The flow chart of plain frontier exploration, driven by hand: waiting, exploring with goals kept,
// replaced and failed, returning to the dock, finishing and the ways to fail.
#include "components/explorer/core/explorer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "components/common/core/errors.h"

namespace ralc::explorer {
namespace {

constexpr TimeNs kSecond = 1'000'000'000;

PlannerProposal Target(std::uint32_t cycle, double x, double y) { return {cycle, true, Pose2{x, y, 0}, "target"}; }
PlannerProposal None(std::uint32_t cycle) { return {cycle, false, {}, "no frontier"}; }
// The flow chart without the turns on the spot at the dock (their own test below).
ExplorerOptions NoLookAround() {
  ExplorerOptions o;
  o.look_around_steps = 0;
  return o;
}

TEST(Explorer, WaitsForMapAndPoseThenFollowsTheFrontierPlanner) {
  Explorer e(NoLookAround());
  EXPECT_FALSE(e.Cycle(0));
  EXPECT_EQ(e.state().phase, Phase::kWaiting);
  e.SetMapReceived(kSecond);
  e.SetPose(Pose2{1, 2, 0}, kSecond);
  EXPECT_FALSE(e.Cycle(kSecond));
  EXPECT_EQ(e.state().phase, Phase::kExploring);
  ASSERT_TRUE(e.dock());
  EXPECT_EQ(e.dock()->x, 1);
  // No proposal yet: wait.
  EXPECT_FALSE(e.Cycle(2 * kSecond));
  EXPECT_NE(e.state().message.find("waiting"), std::string::npos);
  e.OnProposal(Target(e.state().cycle, 4, 2));
  const auto g = e.Cycle(3 * kSecond);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->target.x, 4);
  EXPECT_FALSE(g->to_dock);
  // A proposal near the current goal keeps it; a far one replaces it.
  e.OnProposal(Target(e.state().cycle, 4.3, 2));
  EXPECT_FALSE(e.Cycle(4 * kSecond));
  e.OnProposal(Target(e.state().cycle, 8, 2));
  const auto g2 = e.Cycle(5 * kSecond);
  ASSERT_TRUE(g2);
  EXPECT_GT(g2->id, g->id);
  EXPECT_EQ(e.state().goals_sent, 2u);
  EXPECT_NEAR(e.state().elapsed_s, 5.0, 1e-9);
}

TEST(Explorer, ReturnsToTheDockWhenNoFrontierIsLeftAndFinishesThere) {
  ExplorerOptions o = NoLookAround();
  o.no_frontier_cycles = 2;
  Explorer e(o);
  e.SetMapReceived(0);
  e.SetPose(Pose2{0.5, 0.5, 0}, 0);
  e.Cycle(0);
  e.OnProposal(Target(e.state().cycle, 3, 0));
  const auto g = e.Cycle(kSecond);
  ASSERT_TRUE(g);
  e.OnNavigation({g->id, NavOutcome::kReached, "reached"});
  e.OnProposal(None(e.state().cycle));
  EXPECT_FALSE(e.Cycle(2 * kSecond));
  EXPECT_EQ(e.state().phase, Phase::kExploring);
  EXPECT_EQ(e.state().goals_reached, 1u);
  e.OnProposal(None(e.state().cycle));
  const auto dock = e.Cycle(3 * kSecond);
  ASSERT_TRUE(dock);
  EXPECT_TRUE(dock->to_dock);
  EXPECT_EQ(dock->target.x, 0.5);
  EXPECT_EQ(e.state().phase, Phase::kReturning);
  EXPECT_NE(e.state().message.find("no frontier for 2 cycles"), std::string::npos) << e.state().message;
  // One failed attempt is retried; then reaching the dock finishes.
  e.OnNavigation({dock->id, NavOutcome::kFailed, "blocked"});
  const auto again = e.Cycle(4 * kSecond);
  ASSERT_TRUE(again);
  EXPECT_TRUE(again->to_dock);
  e.OnNavigation({again->id, NavOutcome::kReached, "reached"});
  EXPECT_FALSE(e.Cycle(5 * kSecond));
  EXPECT_EQ(e.state().phase, Phase::kFinished);
  EXPECT_TRUE(e.state().finished);
  EXPECT_TRUE(e.state().returned_to_dock);
  EXPECT_FALSE(e.Cycle(6 * kSecond)) << "nothing after the end";
}

TEST(Explorer, FinishesWithoutTheDockWhenItCannotGetThere) {
  ExplorerOptions o = NoLookAround();
  o.no_frontier_cycles = 1;
  o.dock_attempts = 2;
  Explorer e(o);
  e.SetMapReceived(0);
  e.SetPose(Pose2{}, 0);
  e.Cycle(0);
  e.OnProposal(None(e.state().cycle));
  auto g = e.Cycle(kSecond);
  ASSERT_TRUE(g && g->to_dock);
  e.OnNavigation({g->id, NavOutcome::kFailed, "unreachable"});
  g = e.Cycle(2 * kSecond);
  ASSERT_TRUE(g && g->to_dock);
  e.OnNavigation({g->id, NavOutcome::kFailed, "unreachable"});
  e.Cycle(3 * kSecond);
  EXPECT_EQ(e.state().phase, Phase::kFinished);
  EXPECT_FALSE(e.state().returned_to_dock);
  EXPECT_NE(e.state().message.find("could not return to the dock (unreachable)"), std::string::npos)
      << e.state().message;
}

TEST(Explorer, FailsOnTooManyFailedGoalsOrNoMap) {
  ExplorerOptions o = NoLookAround();
  o.max_consecutive_failures = 3;
  Explorer e(o);
  e.SetMapReceived(0);
  e.SetPose(Pose2{}, 0);
  e.Cycle(0);
  for (int k = 0; k < 3; ++k) {
    e.OnProposal(Target(e.state().cycle, 5.0 * (k + 1), 0));
    const auto g = e.Cycle((k + 1) * kSecond);
    ASSERT_TRUE(g) << k;
    e.OnNavigation({g->id, NavOutcome::kFailed, "timeout"});
    e.OnNavigation({g->id + 100, NavOutcome::kReached, "someone else's goal"});  // ignored
  }
  e.Cycle(10 * kSecond);
  EXPECT_EQ(e.state().phase, Phase::kFailed);
  EXPECT_EQ(e.state().goals_failed, 3u);
  EXPECT_NE(e.state().message.find("3 goals failed in a row (last: timeout)"), std::string::npos) << e.state().message;
  EXPECT_FALSE(e.state().finished);

  ExplorerOptions quick = NoLookAround();
  quick.start_timeout_s = 2;
  Explorer lonely(quick);
  lonely.SetPose(Pose2{}, 0);
  lonely.Cycle(0);
  lonely.Cycle(3 * kSecond);
  EXPECT_EQ(lonely.state().phase, Phase::kFailed);
  EXPECT_NE(lonely.state().message.find("no map"), std::string::npos) << lonely.state().message;

  // With the wall time given, the start waits the timeout of both: a simulation running ahead (lockstep,
  // slow discovery) does not end it early.
  Explorer patient(quick);
  patient.SetPose(Pose2{}, 0);
  patient.Cycle(0, 0.0);
  patient.Cycle(3 * kSecond, 0.5);
  EXPECT_EQ(patient.state().phase, Phase::kWaiting) << patient.state().message;
  patient.Cycle(4 * kSecond, 2.5);
  EXPECT_EQ(patient.state().phase, Phase::kFailed);
  Explorer slow_sim(quick);  // and a slow simulation neither
  slow_sim.SetPose(Pose2{}, 0);
  slow_sim.Cycle(0, 0.0);
  slow_sim.Cycle(1 * kSecond, 5.0);
  EXPECT_EQ(slow_sim.state().phase, Phase::kWaiting) << slow_sim.state().message;
}

TEST(Explorer, ASuccessResetsTheFailureCount) {
  ExplorerOptions o = NoLookAround();
  o.max_consecutive_failures = 2;
  Explorer e(o);
  e.SetMapReceived(0);
  e.SetPose(Pose2{}, 0);
  e.Cycle(0);
  const NavOutcome outcomes[] = {NavOutcome::kFailed, NavOutcome::kReached, NavOutcome::kFailed};
  for (int k = 0; k < 3; ++k) {
    e.OnProposal(Target(e.state().cycle, 5.0 * (k + 1), 0));
    const auto g = e.Cycle((k + 1) * kSecond);
    ASSERT_TRUE(g);
    e.OnNavigation({g->id, outcomes[k], "x"});
  }
  e.OnProposal(Target(e.state().cycle, 40, 0));
  EXPECT_TRUE(e.Cycle(5 * kSecond));
  EXPECT_EQ(e.state().phase, Phase::kExploring);
}

TEST(Explorer, LooksAroundAtTheDockAtTheStartAndAfterTheReturn) {
  ExplorerOptions o;
  o.no_frontier_cycles = 1;
  ASSERT_EQ(o.look_around_steps, 4) << "the default";
  Explorer e(o);
  e.SetMapReceived(0);
  e.SetPose(Pose2{1, 2, 3.0}, 0);
  // Four quarter turns on the spot, counter-clockwise, ending at the start's heading; the planner's
  // proposals wait meanwhile, and a failed turn is skipped without counting as a failed goal.
  auto turns = [&](TimeNs t0, const Pose2& at, std::uint32_t fail_turn) -> std::optional<Goal> {
    auto g = e.Cycle(t0);
    for (std::uint32_t k = 1; k <= 4; ++k) {
      SCOPED_TRACE(k);
      EXPECT_TRUE(g);
      if (!g) return std::nullopt;
      EXPECT_TRUE(g->look_around);
      EXPECT_FALSE(g->to_dock);
      EXPECT_EQ(g->target.x, at.x);
      EXPECT_EQ(g->target.y, at.y);
      EXPECT_NEAR(pose_graph::WrapAngle(g->target.theta - at.theta - k * 1.5707963267948966), 0, 1e-9);
      EXPECT_NE(e.state().message.find("turn " + std::to_string(k) + " of 4"), std::string::npos) << e.state().message;
      e.OnProposal(Target(e.state().cycle, 9, 9));
      EXPECT_FALSE(e.Cycle(t0 + (2 * k - 1) * kSecond)) << "still turning";
      e.OnNavigation({g->id, k == fail_turn ? NavOutcome::kFailed : NavOutcome::kReached, "x"});
      e.SetPose(Pose2{at.x, at.y, g->target.theta}, 0);
      g = e.Cycle(t0 + 2 * k * kSecond);
    }
    return g;
  };
  const auto first = turns(0, Pose2{1, 2, 3.0}, 2);
  EXPECT_EQ(e.state().phase, Phase::kExploring);
  ASSERT_TRUE(first) << "the frontier's goal once the turn is complete";
  EXPECT_FALSE(first->look_around);
  EXPECT_EQ(first->target.x, 9);
  // Nothing left: back to the dock, then the turn again where the robot stopped, then finished.
  e.OnNavigation({first->id, NavOutcome::kReached, "x"});
  e.OnProposal(None(e.state().cycle));
  const auto dock = e.Cycle(20 * kSecond);
  ASSERT_TRUE(dock && dock->to_dock);
  e.OnNavigation({dock->id, NavOutcome::kReached, "x"});
  e.SetPose(Pose2{1.1, 2, 3.0}, 0);
  EXPECT_FALSE(turns(21 * kSecond, Pose2{1.1, 2, 3.0}, 0));
  EXPECT_EQ(e.state().phase, Phase::kFinished);
  EXPECT_TRUE(e.state().returned_to_dock);
  EXPECT_NE(e.state().message.find("back at the dock"), std::string::npos) << e.state().message;
  EXPECT_EQ(e.state().goals_failed, 1u);
}

// The R-ALC flow chart: region discovery (ALC before frontier), refinement (PGS), completion, the next
// region, global stabilization, the return.
PlannerProposal InRegion(PlannerProposal p, std::uint32_t region) {
  p.region_id = region;
  return p;
}
PlannerProposal Alc(std::uint32_t cycle, std::uint32_t region, bool active, double x, double y) {
  PlannerProposal p;
  p.cycle = cycle;
  p.region_id = region;
  p.valid = active;
  p.target = Pose2{x, y, 0.5};
  p.utility = active ? 40 : 2;
  p.reason = active ? "ALC target" : "ALC inactive";
  return p;
}
PlannerProposal Pgs(std::uint32_t cycle, std::uint32_t region, std::optional<Pose2> waypoint) {
  PlannerProposal p;
  p.cycle = cycle;
  p.region_id = region;
  p.valid = waypoint.has_value();
  p.done = !waypoint;
  if (waypoint) p.target = *waypoint;
  p.reason = waypoint ? "hull vertex" : "tour done";
  return p;
}

TEST(Explorer, RalcExploresRegionByRegionThenStabilizesAndReturns) {
  ExplorerOptions o = NoLookAround();
  o.method = "ralc";
  o.no_frontier_cycles = 1;
  Explorer e(o);
  TimeNs t = 0;
  auto cycle = [&] { return e.Cycle(t += kSecond); };
  e.SetMapReceived(0);
  e.SetPose(Pose2{0, 0, 0}, 0);
  cycle();
  ASSERT_EQ(e.state().phase, Phase::kExploring);
  // No region yet: a frontier is known, but the explorer waits for the region manager.
  e.OnProposal(InRegion(Target(e.state().cycle, 3, 0), 0));
  EXPECT_FALSE(cycle());
  EXPECT_EQ(e.state().active_region, 0u);
  EXPECT_NE(e.state().message.find("waiting for the next region"), std::string::npos) << e.state().message;
  e.SetActiveRegion(1);
  // The frontier planner's answer for another region is not taken.
  e.OnProposal(InRegion(Target(e.state().cycle, 3, 0), 0));
  EXPECT_FALSE(cycle());
  EXPECT_EQ(e.state().active_region, 1u);
  e.OnProposal(InRegion(Target(e.state().cycle, 1, 1), 1));
  e.OnAlcProposal(Alc(e.state().cycle, 1, false, 2, 2));
  auto g = cycle();
  ASSERT_TRUE(g);
  EXPECT_EQ(g->source, Planner::kFrontier);
  // An active ALC target wins over the frontier, and is followed to its end.
  e.OnProposal(InRegion(Target(e.state().cycle, 1.5, -1), 1));
  e.OnAlcProposal(Alc(e.state().cycle, 1, true, 2, 2));
  const auto alc = cycle();
  ASSERT_TRUE(alc);
  EXPECT_EQ(alc->source, Planner::kAlc);
  EXPECT_EQ(alc->target.theta, 0.5);
  EXPECT_EQ(alc->tolerance_m, o.alc_tolerance_m);
  EXPECT_EQ(e.state().active_planner, Planner::kAlc);
  e.OnProposal(InRegion(Target(e.state().cycle, 5, 5), 1));
  EXPECT_FALSE(cycle()) << "the ALC goal continues";
  // Reached: the ALC proposal computed before the outcome was known is not taken again.
  e.OnNavigation({alc->id, NavOutcome::kReached, "reached"});
  e.OnAlcProposal(Alc(e.state().cycle, 1, true, 2, 2));
  e.OnProposal(InRegion(Target(e.state().cycle, 5, 5), 1));
  g = cycle();
  ASSERT_TRUE(g);
  EXPECT_EQ(g->source, Planner::kFrontier);
  EXPECT_EQ(e.state().alc_goals, 1u);
  // No frontier left in region 1: refinement, the PGS tour.
  e.OnNavigation({g->id, NavOutcome::kReached, "reached"});
  e.OnProposal(InRegion(None(e.state().cycle), 1));
  e.OnAlcProposal(Alc(e.state().cycle, 1, false, 2, 2));
  EXPECT_FALSE(cycle());
  EXPECT_EQ(e.state().phase, Phase::kRefinement);
  e.OnPgsProposal(Pgs(e.state().cycle, 1, Pose2{-1, -1, 0}));
  auto w = cycle();
  ASSERT_TRUE(w);
  EXPECT_EQ(w->source, Planner::kPgs);
  EXPECT_EQ(w->target.x, -1);
  e.OnNavigation({w->id, NavOutcome::kFailed, "unreachable"});
  e.OnPgsProposal(Pgs(e.state().cycle, 1, Pose2{-1, -1, 0}));  // computed before the failure was known
  EXPECT_FALSE(cycle());
  e.OnPgsProposal(Pgs(e.state().cycle, 1, Pose2{1, -1, 0}));
  w = cycle();
  ASSERT_TRUE(w);
  EXPECT_EQ(w->target.x, 1);
  e.OnNavigation({w->id, NavOutcome::kReached, "reached"});
  cycle();
  e.OnPgsProposal(Pgs(e.state().cycle, 1, std::nullopt));
  EXPECT_FALSE(cycle());
  // Completed: between regions until the region manager opens the next one (its old array is stale).
  EXPECT_EQ(e.state().phase, Phase::kExploring);
  EXPECT_EQ(e.state().completed_regions, 1u);
  EXPECT_EQ(e.state().active_region, 0u);
  EXPECT_NE(e.state().message.find("region 1 completed"), std::string::npos) << e.state().message;
  e.OnProposal(InRegion(Target(e.state().cycle, 6, 0), 0));
  EXPECT_FALSE(cycle());
  EXPECT_EQ(e.state().active_region, 0u);
  e.SetActiveRegion(2);
  e.OnProposal(InRegion(None(e.state().cycle), 2));
  EXPECT_FALSE(cycle());
  EXPECT_EQ(e.state().phase, Phase::kRefinement);
  EXPECT_EQ(e.state().active_region, 2u);
  e.OnPgsProposal(Pgs(e.state().cycle, 2, std::nullopt));
  cycle();
  EXPECT_EQ(e.state().completed_regions, 2u);
  // No frontier anywhere: global stabilization, then the dock.
  e.OnProposal(InRegion(None(e.state().cycle), 0));
  EXPECT_FALSE(cycle());
  EXPECT_EQ(e.state().phase, Phase::kStabilizing);
  e.OnPgsProposal(Pgs(e.state().cycle, 1, Pose2{0, 0, 0}));  // a region's tour: not the global one
  EXPECT_FALSE(cycle());
  e.OnPgsProposal(Pgs(e.state().cycle, 0, Pose2{4, 4, 0}));
  w = cycle();
  ASSERT_TRUE(w);
  e.OnNavigation({w->id, NavOutcome::kReached, "reached"});
  cycle();
  e.OnPgsProposal(Pgs(e.state().cycle, 0, std::nullopt));
  const auto dock = cycle();
  ASSERT_TRUE(dock);
  EXPECT_TRUE(dock->to_dock);
  EXPECT_EQ(e.state().phase, Phase::kReturning);
  e.OnNavigation({dock->id, NavOutcome::kReached, "reached"});
  cycle();
  EXPECT_EQ(e.state().phase, Phase::kFinished);
  EXPECT_EQ(e.state().goals_failed, 1u);
  EXPECT_EQ(e.state().pgs_goals, 3u);
  EXPECT_EQ(e.state().region_tour_goals, (std::vector<std::uint32_t>{2, 0}));
  EXPECT_EQ(e.state().global_tour_goals, 1u);
}

TEST(Explorer, RalcFailsWithoutARegionManagerAndAlcv2HasNoRegions) {
  ExplorerOptions o = NoLookAround();
  o.method = "ralc";
  o.region_timeout_cycles = 3;
  Explorer e(o);
  e.SetMapReceived(0);
  e.SetPose(Pose2{0, 0, 0}, 0);
  TimeNs t = 0;
  e.Cycle(t += kSecond);
  for (int i = 0; i < 5 && e.state().phase == Phase::kExploring; ++i) {
    e.OnProposal(Target(e.state().cycle, 3, 0));
    EXPECT_FALSE(e.Cycle(t += kSecond));
  }
  EXPECT_EQ(e.state().phase, Phase::kFailed);
  EXPECT_NE(e.state().message.find("region manager"), std::string::npos) << e.state().message;

  o.method = "alcv2";
  o.no_frontier_cycles = 1;
  o.planner_timeout_cycles = 2;
  Explorer a(o);
  a.SetMapReceived(0);
  a.SetPose(Pose2{0, 0, 0}, 0);
  a.Cycle(t += kSecond);
  a.OnProposal(Target(a.state().cycle, 3, 0));
  a.OnAlcProposal(Alc(a.state().cycle, 0, true, -2, 0));
  const auto g = a.Cycle(t += kSecond);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->source, Planner::kAlc);
  a.OnNavigation({g->id, NavOutcome::kFailed, "blocked"});
  a.OnProposal(None(a.state().cycle));
  EXPECT_FALSE(a.Cycle(t += kSecond));
  EXPECT_EQ(a.state().phase, Phase::kStabilizing);
  // No PGS planner answering: after planner_timeout_cycles the tour counts as skipped.
  for (int i = 0; i < 4 && a.state().phase == Phase::kStabilizing; ++i) a.Cycle(t += kSecond);
  EXPECT_EQ(a.state().phase, Phase::kReturning);
  EXPECT_NE(a.state().message.find("tour skipped"), std::string::npos) << a.state().message;
}

// A checkpoint's progress restored (issue #8): the regions after the checkpoint are forgotten, the goal is
// dropped, and the explorer waits between regions for the region manager to open the next one.
TEST(Explorer, RestoringProgressGoesBackToBetweenRegions) {
  ExplorerOptions o = NoLookAround();
  o.method = "ralc";
  o.no_frontier_cycles = 1;
  Explorer e(o);
  EXPECT_THROW(e.RestoreProgress({}, "too early"), std::logic_error);
  TimeNs t = 0;
  auto cycle = [&] { return e.Cycle(t += kSecond); };
  e.SetMapReceived(0);
  e.SetPose(Pose2{0, 0, 0}, 0);
  cycle();
  e.SetActiveRegion(1);
  e.OnProposal(InRegion(Target(e.state().cycle, 1, 1), 1));
  const auto g = cycle();
  ASSERT_TRUE(g);
  ASSERT_EQ(e.state().active_region, 1u);
  const Progress at_start = e.progress();
  EXPECT_TRUE(at_start.completed_ids.empty());
  ASSERT_TRUE(at_start.dock);

  Progress p;
  p.completed_ids = {1, 2};
  p.region_tour_goals = {7, 5};
  p.dock = Pose2{0.5, 0, 0};
  const std::uint32_t cycle_before = e.state().cycle;
  e.RestoreProgress(p, "restored from the checkpoint after region 2");
  EXPECT_EQ(e.state().phase, Phase::kExploring);
  EXPECT_EQ(e.state().completed_regions, 2u);
  EXPECT_EQ(e.state().region_tour_goals, (std::vector<std::uint32_t>{7, 5}));
  EXPECT_EQ(e.state().active_region, 0u);
  EXPECT_EQ(e.state().goal_id, 0u);
  EXPECT_FALSE(e.goal());
  EXPECT_EQ(e.dock()->x, 0.5);
  EXPECT_NE(e.state().message.find("restored"), std::string::npos) << e.state().message;
  // Cycles go on; a stale array naming a completed region is not taken; region 3 is.
  e.SetActiveRegion(2);
  e.OnProposal(InRegion(Target(e.state().cycle, 1, 1), 0));
  EXPECT_FALSE(cycle());
  EXPECT_GT(e.state().cycle, cycle_before);
  EXPECT_EQ(e.state().active_region, 0u);
  e.SetActiveRegion(3);
  e.OnProposal(InRegion(Target(e.state().cycle, 2, 2), 3));
  const auto g3 = cycle();
  ASSERT_TRUE(g3);
  EXPECT_EQ(e.state().active_region, 3u);
  EXPECT_EQ(g3->target.x, 2);

  ExplorerOptions a = NoLookAround();
  a.method = "alcv2";
  Explorer alcv2(a);
  EXPECT_THROW(alcv2.RestoreProgress(p, "no regions"), std::logic_error);
}

TEST(Explorer, ARestartedExplorerTakesOverTheManagersCompletedRegionsAndTheDock) {
  // docs/faults.md: a restarted explorer starts where the robot is, then takes over what the region
  // manager completed and the map's first keyframe as the dock; the region in progress goes on.
  ExplorerOptions o = NoLookAround();
  o.method = "ralc";
  Explorer e(o);
  EXPECT_THROW(e.TakeOver({}), std::logic_error) << "before the exploration started";
  TimeNs t = 0;
  auto cycle = [&] { return e.Cycle(t += kSecond); };
  e.SetMapReceived(0);
  e.SetPose(Pose2{3, 1, 0}, 0);
  e.SetActiveRegion(3);
  cycle();
  ASSERT_EQ(e.state().phase, Phase::kExploring);
  EXPECT_EQ(e.dock()->x, 3) << "where it started";
  Progress p;
  p.completed_ids = {1, 2};
  p.dock = Pose2{0, 0, 0};
  e.TakeOver(p);
  EXPECT_EQ(e.state().completed_regions, 2u);
  EXPECT_EQ(e.state().region_tour_goals, (std::vector<std::uint32_t>{0, 0}));
  EXPECT_EQ(e.dock()->x, 0);
  EXPECT_EQ(e.progress().completed_ids, (std::vector<std::uint32_t>{1, 2}));
  EXPECT_NE(e.state().message.find("2 regions completed"), std::string::npos) << e.state().message;
  // Region 3, the manager's, is explored on; a completed one is not taken again.
  e.OnProposal(InRegion(Target(e.state().cycle, 4, 1), 3));
  const auto g = cycle();
  ASSERT_TRUE(g);
  EXPECT_EQ(e.state().active_region, 3u);
  EXPECT_EQ(g->target.x, 4);
  // Without regions only the dock is taken over.
  ExplorerOptions a = NoLookAround();
  a.method = "alcv2";
  Explorer alcv2(a);
  alcv2.SetMapReceived(0);
  alcv2.SetPose(Pose2{3, 1, 0}, 0);
  alcv2.Cycle(kSecond);
  alcv2.TakeOver(p);
  EXPECT_EQ(alcv2.state().completed_regions, 0u);
  EXPECT_EQ(alcv2.dock()->x, 0);
}

// Region 1 of a ralc exploration: opened, no frontier in it, a PGS tour with no vertex, completed.
void CompleteRegion1(Explorer& e, const std::function<std::optional<Goal>()>& cycle) {
  e.SetActiveRegion(1);
  cycle();
  e.OnProposal(InRegion(None(e.state().cycle), 1));
  cycle();
  ASSERT_EQ(e.state().phase, Phase::kRefinement);
  e.OnPgsProposal(Pgs(e.state().cycle, 1, std::nullopt));
  cycle();
  ASSERT_EQ(e.state().completed_regions, 1u);
}

// Exploration recovery (issue #8): after a checkpointed region, goals that keep failing send the robot
// back to the dock; when it cannot get there it asks to be returned by hand; then it asks for the restore,
// and the restored progress resumes with a turn at the dock. A failed restore ends the exploration.
TEST(Explorer, RecoversFromTheLatestCheckpointWhenGoalsKeepFailing) {
  ExplorerOptions o;
  o.method = "ralc";
  o.no_frontier_cycles = 1;
  o.look_around_steps = 2;
  o.recovery_after_failures = 3;
  o.return_wait_cycles = 2;
  Explorer e(o);
  TimeNs t = 0;
  auto cycle = [&] { return e.Cycle(t += kSecond); };
  e.SetMapReceived(0);
  e.SetPose(Pose2{0, 0, 0}, 0);
  // The start's turns.
  for (int k = 0; k < 2; ++k) {
    const auto turn = cycle();
    ASSERT_TRUE(turn && turn->look_around);
    e.OnNavigation({turn->id, NavOutcome::kReached, "turned"});
  }
  // Region 1: no frontier, a tour, completed.
  ASSERT_NO_FATAL_FAILURE(CompleteRegion1(e, cycle));
  // Region 2: frontier goals that fail are part of exploring (no recovery) ...
  e.SetActiveRegion(2);
  for (int k = 0; k < 4; ++k) {
    e.OnProposal(InRegion(Target(e.state().cycle, 3.0 + k, 0), 2));
    const auto g = cycle();
    ASSERT_TRUE(g) << k << ": " << e.state().message;
    EXPECT_EQ(e.state().phase, Phase::kExploring);
    e.OnNavigation({g->id, NavOutcome::kFailed, "unreachable: no path"});
  }
  // ... hull vertices the robot cannot get back to are the failure.
  e.OnProposal(InRegion(None(e.state().cycle), 2));
  cycle();
  ASSERT_EQ(e.state().phase, Phase::kRefinement);
  for (int k = 0; k < 3; ++k) {
    if (k > 0) cycle();
    e.OnPgsProposal(Pgs(e.state().cycle, 2, Pose2{1.0 + k, 1, 0}));
    const auto w = cycle();
    ASSERT_TRUE(w && w->source == Planner::kPgs) << k << ": " << e.state().message;
    e.OnNavigation({w->id, NavOutcome::kFailed, "unreachable: no path"});
  }
  e.OnPgsProposal(Pgs(e.state().cycle, 2, Pose2{5, 1, 0}));
  auto dock = cycle();
  ASSERT_EQ(e.state().phase, Phase::kRecovering) << e.state().message;
  EXPECT_NE(e.state().message.find("3 places the robot had been to unreachable"), std::string::npos)
      << e.state().message;
  EXPECT_NE(e.state().message.find("checkpoint of region 1"), std::string::npos) << e.state().message;
  EXPECT_EQ(e.state().recoveries, 1u);
  ASSERT_TRUE(dock && dock->to_dock);
  // The dock cannot be reached: three tries, then a return by hand.
  for (int k = 0; k < o.dock_attempts; ++k) {
    ASSERT_TRUE(dock && dock->to_dock) << k;
    e.OnNavigation({dock->id, NavOutcome::kFailed, "blocked"});
    dock = cycle();
  }
  EXPECT_FALSE(dock);
  EXPECT_EQ(e.state().return_requests, 1u);
  EXPECT_TRUE(e.state().returned_by_hand);
  EXPECT_EQ(e.state().restore_requests, 0u);
  for (int k = 0; k < o.return_wait_cycles; ++k) cycle();
  EXPECT_EQ(e.state().restore_requests, 1u) << e.state().message;
  EXPECT_EQ(e.state().phase, Phase::kRecovering);
  cycle();
  EXPECT_NE(e.state().message.find("waiting for the checkpoint's restore"), std::string::npos);
  e.OnRestoreFailed(7, "not ours");  // another request's answer
  EXPECT_EQ(e.state().phase, Phase::kRecovering);
  // The checkpoint after region 1 restored: between regions, turning at the dock first.
  e.SetPose(Pose2{0, 0, 0}, 0);
  e.RestoreProgress({{1}, {1}, Pose2{0, 0, 0}}, "restored from the checkpoint after region 1");
  EXPECT_EQ(e.state().phase, Phase::kExploring);
  EXPECT_EQ(e.state().completed_regions, 1u);
  const auto turn = cycle();
  ASSERT_TRUE(turn && turn->look_around) << e.state().message;

  // A hull vertex after hull vertex out of reach is the same signal, in refinement; a failed restore ends it.
  Explorer f(o);
  t = 0;
  f.SetMapReceived(0);
  f.SetPose(Pose2{0, 0, 0}, 0);
  auto fcycle = [&] { return f.Cycle(t += kSecond); };
  for (int k = 0; k < 2; ++k) {
    const auto turn2 = fcycle();
    f.OnNavigation({turn2->id, NavOutcome::kReached, "turned"});
  }
  f.SetActiveRegion(1);
  fcycle();
  f.OnProposal(InRegion(None(f.state().cycle), 1));
  fcycle();
  f.OnPgsProposal(Pgs(f.state().cycle, 1, std::nullopt));
  fcycle();
  f.SetActiveRegion(2);
  f.OnProposal(InRegion(None(f.state().cycle), 2));
  fcycle();
  ASSERT_EQ(f.state().phase, Phase::kRefinement);
  std::optional<Goal> w;
  for (int k = 0; k < 3; ++k) {
    if (k > 0) {
      EXPECT_FALSE(fcycle()) << "the failure taken in; the planner's next vertex comes after it";
    }
    f.OnPgsProposal(Pgs(f.state().cycle, 2, Pose2{1.0 + k, 1, 0}));
    w = fcycle();
    ASSERT_TRUE(w && w->source == Planner::kPgs) << k << ": " << f.state().message;
    f.OnNavigation({w->id, NavOutcome::kFailed, "unreachable: no path"});
  }
  f.OnPgsProposal(Pgs(f.state().cycle, 2, Pose2{5, 1, 0}));
  const auto back = fcycle();
  ASSERT_EQ(f.state().phase, Phase::kRecovering) << f.state().message;
  EXPECT_NE(f.state().message.find("places the robot had been to unreachable"), std::string::npos);
  f.OnNavigation({back->id, NavOutcome::kReached, "at the dock"});
  fcycle();
  EXPECT_EQ(f.state().restore_requests, 1u);
  EXPECT_FALSE(f.state().returned_by_hand);
  f.OnRestoreFailed(1, "no checkpoint verifies");
  EXPECT_EQ(f.state().phase, Phase::kFailed);
  EXPECT_NE(f.state().message.find("no checkpoint verifies"), std::string::npos);
}

// A frontier goal the navigator finds no way to at all from where the robot stands
// (NavigationStatus.no_path_from_robot: the map shuts the robot in) counts as a place out of reach,
// unlike a frontier goal that merely fails: three in a row start the recovery.
TEST(Explorer, GoalsWithNoWayFromTheRobotStartTheRecovery) {
  ExplorerOptions o;
  o.method = "ralc";
  o.no_frontier_cycles = 1;
  o.look_around_steps = 0;
  o.recovery_after_failures = 3;
  Explorer e(o);
  TimeNs t = 0;
  auto cycle = [&] { return e.Cycle(t += kSecond); };
  e.SetMapReceived(0);
  e.SetPose(Pose2{0, 0, 0}, 0);
  ASSERT_NO_FATAL_FAILURE(CompleteRegion1(e, cycle));
  e.SetActiveRegion(2);
  for (int k = 0; k < 3; ++k) {
    e.OnProposal(InRegion(Target(e.state().cycle, 3.0 + k, 0), 2));
    const auto g = cycle();
    ASSERT_TRUE(g) << k << ": " << e.state().message;
    ASSERT_EQ(e.state().phase, Phase::kExploring) << k;
    // The message alone does not count (it is for people); the flag does.
    e.OnNavigation({g->id, NavOutcome::kFailed, "unreachable: no path from (0, 0) to (3, 0)", k > 0});
  }
  e.OnProposal(InRegion(Target(e.state().cycle, 7.0, 0), 2));
  const auto g = cycle();
  EXPECT_EQ(e.state().phase, Phase::kExploring) << "two in a row only: " << e.state().message;
  ASSERT_TRUE(g);
  e.OnNavigation({g->id, NavOutcome::kFailed, "unreachable: no path", true});
  e.OnProposal(InRegion(Target(e.state().cycle, 8.0, 0), 2));
  cycle();
  EXPECT_EQ(e.state().phase, Phase::kRecovering) << e.state().message;
}

TEST(Explorer, OptionsRejectAnUnknownMethod) {
  for (const char* m : {"frontier", "ralc", "ralc-nomarg", "alcv2"}) {
    EXPECT_EQ(ExplorerOptions::Schema().Load(YAML::Load(std::string("method: ") + m), "explorer.yaml").method, m);
  }
  EXPECT_THROW(ExplorerOptions::Schema().Load(YAML::Load("method: magic"), "explorer.yaml"), common::InputError);
  EXPECT_THROW(ExplorerOptions::Schema().Load(YAML::Load("cycle_period_s: 0"), "explorer.yaml"), common::InputError);
}

// --- Operator control (`ralc ctl`, `ralc teleop`). --------------------------------------------------------

ControlRequest Ask(ControlRequest::Kind kind, std::uint64_t id, Pose2 target = {}, bool use_yaw = false) {
  ControlRequest r;
  r.id = id;
  r.kind = kind;
  r.target = target;
  r.use_yaw = use_yaw;
  r.source = "test";
  return r;
}

// An exploring explorer with a frontier goal out (returned through *goal).
Explorer Exploring(Goal* goal) {
  Explorer e(NoLookAround());
  e.SetMapReceived(0);
  e.SetPose(Pose2{1, 1, 0}, 0);
  e.Cycle(0);
  e.OnProposal(Target(e.state().cycle, 4, 1));
  *goal = *e.Cycle(kSecond);
  return e;
}

TEST(ExplorerControl, PauseHoldsTheFlowChartAndResumeSendsItsGoalAgain) {
  using Kind = ControlRequest::Kind;
  Goal g;
  Explorer e = Exploring(&g);
  const auto sent = e.state().goals_sent;
  const auto paused = e.Control(Ask(Kind::kPause, 11));
  EXPECT_TRUE(paused.accepted);
  ASSERT_TRUE(paused.goal);
  EXPECT_TRUE(paused.goal->cancel);  // the navigator stops
  EXPECT_EQ(e.state().control, ControlMode::kPaused);
  EXPECT_EQ(e.state().control_id, 11u);
  // Paused: no goal for the proposals, no counting of no-frontier cycles, even for many cycles.
  for (int k = 2; k < 20; ++k) {
    e.OnProposal(k % 2 ? Target(e.state().cycle, 9, 9) : None(e.state().cycle));
    EXPECT_FALSE(e.Cycle(k * kSecond));
  }
  EXPECT_EQ(e.state().phase, Phase::kExploring);
  EXPECT_EQ(e.state().goals_sent, sent);
  // The navigator's report for the canceled goal changes nothing.
  e.OnNavigation({g.id, NavOutcome::kCanceled, "canceled"});
  const auto resumed = e.Control(Ask(Kind::kResume, 12));
  EXPECT_TRUE(resumed.accepted) << resumed.message;
  ASSERT_TRUE(resumed.goal);
  EXPECT_FALSE(resumed.goal->cancel);
  EXPECT_GT(resumed.goal->id, paused.goal->id);  // a new id: the navigator takes it as a new goal
  EXPECT_EQ(resumed.goal->target.x, g.target.x);
  EXPECT_EQ(e.state().control, ControlMode::kAuto);
  EXPECT_EQ(e.state().goal_id, resumed.goal->id);
  EXPECT_EQ(e.state().goals_sent, sent);  // the same goal, not counted twice
  // The flow chart goes on with it.
  e.OnNavigation({resumed.goal->id, NavOutcome::kReached, "reached"});
  e.OnProposal(Target(e.state().cycle, 6, 1));
  e.Cycle(21 * kSecond);
  EXPECT_EQ(e.state().goals_reached, 1u);
  // Resume when not paused: accepted, nothing to do.
  const auto again = e.Control(Ask(Kind::kResume, 13));
  EXPECT_TRUE(again.accepted);
  EXPECT_FALSE(again.goal);
  EXPECT_EQ(again.message, "not paused");
}

TEST(ExplorerControl, GotoDrivesToTheOperatorsGoalThenWaitsThere) {
  using Kind = ControlRequest::Kind;
  Goal g;
  Explorer e = Exploring(&g);
  const auto r = e.Control(Ask(Kind::kGoto, 21, Pose2{1, 5, 0}));
  ASSERT_TRUE(r.accepted) << r.message;
  ASSERT_TRUE(r.goal);
  EXPECT_EQ(r.goal->source, Planner::kOperator);
  EXPECT_NEAR(r.goal->target.theta, std::atan2(4.0, 0.0), 1e-9);  // facing the way from the robot
  EXPECT_EQ(e.state().control, ControlMode::kGoto);
  EXPECT_FALSE(e.Cycle(2 * kSecond));
  EXPECT_EQ(e.state().control, ControlMode::kGoto);
  e.OnNavigation({r.goal->id, NavOutcome::kReached, "reached goal"});
  EXPECT_FALSE(e.Cycle(3 * kSecond));
  EXPECT_EQ(e.state().control, ControlMode::kPaused);
  EXPECT_NE(e.state().control_message.find("; reached: reached goal"), std::string::npos) << e.state().control_message;
  // Resume returns to the exploration's goal.
  const auto back = e.Control(Ask(Kind::kResume, 22));
  ASSERT_TRUE(back.goal);
  EXPECT_EQ(back.goal->target.x, g.target.x);
  EXPECT_EQ(back.goal->source, Planner::kFrontier);
  // With a heading given it is kept; a non-finite target is refused.
  const auto yaw = e.Control(Ask(Kind::kGoto, 23, Pose2{2, 2, 1.5}, true));
  ASSERT_TRUE(yaw.goal);
  EXPECT_EQ(yaw.goal->target.theta, 1.5);
  const auto bad = e.Control(Ask(Kind::kGoto, 24, Pose2{std::nan(""), 2, 0}));
  EXPECT_FALSE(bad.accepted);
  EXPECT_EQ(e.state().control_id, 24u);
  EXPECT_FALSE(e.state().control_accepted);
}

TEST(ExplorerControl, DockDrivesToTheDockAndIsRefusedBeforeThereIsOne) {
  using Kind = ControlRequest::Kind;
  Explorer fresh(NoLookAround());
  const auto early = fresh.Control(Ask(Kind::kDock, 1));
  EXPECT_FALSE(early.accepted);
  EXPECT_NE(early.message.find("no dock yet"), std::string::npos);
  Goal g;
  Explorer e = Exploring(&g);
  const auto d = e.Control(Ask(Kind::kDock, 2));
  ASSERT_TRUE(d.accepted);
  ASSERT_TRUE(d.goal);
  EXPECT_TRUE(d.goal->to_dock);
  EXPECT_EQ(d.goal->target.x, 1);
  e.OnNavigation({d.goal->id, NavOutcome::kFailed, "unreachable"});
  e.Cycle(2 * kSecond);
  EXPECT_EQ(e.state().control, ControlMode::kPaused);
  EXPECT_NE(e.state().control_message.find("; failed: unreachable"), std::string::npos);
}

TEST(ExplorerControl, TheEstopLatchesRefusesCommandsAndClearingLeavesThePause) {
  using Kind = ControlRequest::Kind;
  Goal g;
  Explorer e = Exploring(&g);
  const auto s = e.Control(Ask(Kind::kEstop, 31));
  EXPECT_TRUE(s.accepted);
  EXPECT_EQ(e.state().control, ControlMode::kEstop);
  EXPECT_EQ(e.state().estop_id, 31u);  // what latched it (a second e-stop does not replace it)
  e.Control(Ask(Kind::kEstop, 39));
  EXPECT_EQ(e.state().estop_id, 31u);
  for (const auto kind : {Kind::kResume, Kind::kGoto, Kind::kDock, Kind::kTeleop}) {
    const auto r = e.Control(Ask(kind, 32, Pose2{2, 2, 0}));
    EXPECT_FALSE(r.accepted);
    EXPECT_FALSE(r.goal);
    EXPECT_NE(r.message.find("e-stop is latched"), std::string::npos) << r.message;
    EXPECT_EQ(e.state().control, ControlMode::kEstop);
  }
  EXPECT_TRUE(e.Control(Ask(Kind::kPause, 33)).accepted);  // harmless
  EXPECT_EQ(e.state().control, ControlMode::kEstop);
  EXPECT_FALSE(e.Cycle(5 * kSecond));
  const auto c = e.Control(Ask(Kind::kEstopClear, 34));
  EXPECT_TRUE(c.accepted);
  EXPECT_EQ(e.state().estop_id, 0u);
  EXPECT_EQ(e.state().control, ControlMode::kPaused);  // resume is explicit
  EXPECT_FALSE(e.Cycle(6 * kSecond));
  const auto r = e.Control(Ask(Kind::kResume, 35));
  ASSERT_TRUE(r.goal);
  EXPECT_EQ(r.goal->target.x, g.target.x);
}

TEST(ExplorerControl, TeleopPausesAndResumeStopsTheRobotWhenNothingWasHeld) {
  using Kind = ControlRequest::Kind;
  Explorer e(NoLookAround());
  e.SetMapReceived(0);
  e.SetPose(Pose2{1, 1, 0}, 0);
  e.Cycle(0);  // exploring, no goal yet
  const auto t = e.Control(Ask(Kind::kTeleop, 41));
  EXPECT_TRUE(t.accepted);
  EXPECT_EQ(e.state().control, ControlMode::kTeleop);
  const auto r = e.Control(Ask(Kind::kResume, 42));
  ASSERT_TRUE(r.goal);
  EXPECT_TRUE(r.goal->cancel);  // nothing to re-send: the teleop's motion is stopped
  EXPECT_EQ(e.state().control, ControlMode::kAuto);
}

TEST(ExplorerControl, AfterTheEndTheDurationStandsAndGotoStillDrives) {
  using Kind = ControlRequest::Kind;
  ExplorerOptions o = NoLookAround();
  o.no_frontier_cycles = 1;
  Explorer e(o);
  e.SetMapReceived(0);
  e.SetPose(Pose2{0, 0, 0}, 0);
  e.Cycle(0);
  e.OnProposal(None(e.state().cycle));
  const auto dock = e.Cycle(kSecond);
  ASSERT_TRUE(dock && dock->to_dock);
  e.OnNavigation({dock->id, NavOutcome::kReached, "reached"});
  e.Cycle(2 * kSecond);
  ASSERT_EQ(e.state().phase, Phase::kFinished);
  const double duration = e.state().elapsed_s;
  const auto go = e.Control(Ask(Kind::kGoto, 51, Pose2{3, 0, 0}));
  ASSERT_TRUE(go.goal);
  e.Cycle(10 * kSecond);
  e.OnNavigation({go.goal->id, NavOutcome::kReached, "reached"});
  e.Cycle(20 * kSecond);
  EXPECT_EQ(e.state().control, ControlMode::kPaused);
  EXPECT_EQ(e.state().elapsed_s, duration);
  EXPECT_EQ(e.state().phase, Phase::kFinished);
  const auto r = e.Control(Ask(Kind::kResume, 52));
  EXPECT_TRUE(r.accepted);
  EXPECT_FALSE(r.goal);  // at the goal already: nothing to stop
  EXPECT_NE(r.message.find("over"), std::string::npos);
}

}  // namespace
}  // namespace ralc::explorer
