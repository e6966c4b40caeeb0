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

TEST(Explorer, WaitsForMapAndPoseThenFollowsTheFrontierPlanner) {
  Explorer e(ExplorerOptions{});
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
  ExplorerOptions o;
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
  ExplorerOptions o;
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
  ExplorerOptions o;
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

  ExplorerOptions quick;
  quick.start_timeout_s = 2;
  Explorer lonely(quick);
  lonely.SetPose(Pose2{}, 0);
  lonely.Cycle(0);
  lonely.Cycle(3 * kSecond);
  EXPECT_EQ(lonely.state().phase, Phase::kFailed);
  EXPECT_NE(lonely.state().message.find("no map"), std::string::npos) << lonely.state().message;
}

TEST(Explorer, ASuccessResetsTheFailureCount) {
  ExplorerOptions o;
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

TEST(Explorer, OptionsRejectAnUnknownMethod) {
  EXPECT_THROW(ExplorerOptions::Schema().Load(YAML::Load("method: magic"), "explorer.yaml"), common::InputError);
  EXPECT_THROW(ExplorerOptions::Schema().Load(YAML::Load("cycle_period_s: 0"), "explorer.yaml"), common::InputError);
}

}  // namespace
}  // namespace ralc::explorer
