// The flow chart of plain frontier exploration, driven by hand: waiting, exploring with goals kept,
// replaced and failed, returning to the dock, finishing and the ways to fail.
#include "components/explorer/core/explorer.h"

#include <gtest/gtest.h>

#include "components/common/core/errors.h"

namespace ralc::explorer {
namespace {

constexpr TimeNs kSecond = 1'000'000'000;

FrontierProposal Target(std::uint32_t cycle, double x, double y) { return {cycle, true, Pose2{x, y, 0}, "target"}; }
FrontierProposal None(std::uint32_t cycle) { return {cycle, false, {}, "no frontier"}; }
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

TEST(Explorer, OptionsRejectAnUnknownMethod) {
  EXPECT_THROW(ExplorerOptions::Schema().Load(YAML::Load("method: magic"), "explorer.yaml"), common::InputError);
  EXPECT_THROW(ExplorerOptions::Schema().Load(YAML::Load("cycle_period_s: 0"), "explorer.yaml"), common::InputError);
}

}  // namespace
}  // namespace ralc::explorer
