#include "components/explorer/core/explorer.h"

#include <cmath>
#include <cstdio>

namespace ralc::explorer {

using common::config::Range;

const common::config::Schema<ExplorerOptions>& ExplorerOptions::Schema() {
  static const auto schema =
      common::config::Schema<ExplorerOptions>()
          .Choice("method", &ExplorerOptions::method, "exploration method", {"frontier"})
          .Field("cycle_period_s", &ExplorerOptions::cycle_period_s, "planning cycle (sim time)",
                 Range<double>{0.05, 60})
          .Field("no_frontier_cycles", &ExplorerOptions::no_frontier_cycles,
                 "cycles in a row without a reachable frontier before returning to the dock", Range<int>{1, 1000})
          .Field("same_target_m", &ExplorerOptions::same_target_m, "a proposal this close keeps the current goal",
                 Range<double>{0, 10})
          .Field("goal_tolerance_m", &ExplorerOptions::goal_tolerance_m, "frontier goals", Range<double>{0.05, 5})
          .Field("dock_tolerance_m", &ExplorerOptions::dock_tolerance_m, "the return to the dock",
                 Range<double>{0.05, 5})
          .Field("max_consecutive_failures", &ExplorerOptions::max_consecutive_failures,
                 "failed goals in a row before the exploration fails", Range<int>{1, 1000})
          .Field("dock_attempts", &ExplorerOptions::dock_attempts, "tries to return to the dock", Range<int>{1, 100})
          .Field("start_timeout_s", &ExplorerOptions::start_timeout_s, "map and pose must arrive within this",
                 Range<double>{0.1, 3600})
          .Field("look_around_steps", &ExplorerOptions::look_around_steps,
                 "turns on the spot at the dock at the start and the end, making one full turn (0: none)",
                 Range<int>{0, 16});
  return schema;
}

const char* ToString(Phase p) {
  switch (p) {
    case Phase::kWaiting: return "waiting";
    case Phase::kExploring: return "exploring";
    case Phase::kReturning: return "returning";
    case Phase::kFinished: return "finished";
    case Phase::kFailed: return "failed";
  }
  return "?";
}

Explorer::Explorer(const ExplorerOptions& options) : options_(options) {}

void Explorer::SetPose(const Pose2& T_map_base, TimeNs) { pose_ = T_map_base; }
void Explorer::SetMapReceived(TimeNs) { have_map_ = true; }
void Explorer::OnProposal(const FrontierProposal& p) {
  if (!proposal_ || p.cycle >= proposal_->cycle) proposal_ = p;
}
void Explorer::OnNavigation(const NavReport& r) {
  if (goal_ && r.goal_id == goal_->id) nav_ = r;
}

void Explorer::Transition(Phase to, const std::string& why) {
  state_.phase = to;
  state_.message = std::string("-> ") + ToString(to) + ": " + why;
  if (to == Phase::kFinished) state_.finished = true;
}

std::optional<Goal> Explorer::Send(const Pose2& target, double tolerance, bool to_dock, bool look_around) {
  goal_ = Goal{next_goal_id_++, target, tolerance, to_dock, look_around};
  nav_.reset();
  ++state_.goals_sent;
  state_.goal_id = goal_->id;
  return goal_;
}

std::optional<Goal> Explorer::StartLookAround() {
  look_headings_.clear();
  const int n = options_.look_around_steps;
  if (n <= 0 || !pose_) return std::nullopt;
  constexpr double kTwoPi = 6.283185307179586;
  for (int k = n; k >= 1; --k) look_headings_.push_back(pose_graph::WrapAngle(pose_->theta + kTwoPi * k / n));
  return NextLookAround();
}

std::optional<Goal> Explorer::NextLookAround() {
  const int n = options_.look_around_steps;
  const int k = n - static_cast<int>(look_headings_.size()) + 1;
  const Pose2 target{pose_->x, pose_->y, look_headings_.back()};  // where the robot is: a turn on the spot
  look_headings_.pop_back();
  if (!state_.message.empty()) state_.message += "; ";
  state_.message += "looking around at the dock: turn " + std::to_string(k) + " of " + std::to_string(n);
  return Send(target, options_.dock_tolerance_m, false, true);
}

std::optional<Goal> Explorer::Cycle(TimeNs now) {
  if (!start_) start_ = now;
  ++state_.cycle;
  state_.elapsed_s = common::NsToSeconds(now - *start_);
  state_.message.clear();
  if (state_.phase == Phase::kFinished || state_.phase == Phase::kFailed) return std::nullopt;

  // The outcome of the current goal.
  bool goal_done = !goal_.has_value();
  std::string nav_message;
  if (goal_ && nav_ && nav_->outcome != NavOutcome::kActive) {
    goal_done = true;
    nav_message = nav_->message;
    if (nav_->outcome == NavOutcome::kReached) {
      ++state_.goals_reached;
      if (!goal_->look_around) consecutive_failures_ = 0;
    } else {
      ++state_.goals_failed;
      if (!goal_->look_around) ++consecutive_failures_;  // a turn that failed is skipped
    }
  }
  const bool reached = goal_done && nav_ && nav_->outcome == NavOutcome::kReached;
  const bool failed = goal_done && nav_ && nav_->outcome != NavOutcome::kReached;
  if (goal_done) {
    if (goal_ && goal_->to_dock && state_.phase == Phase::kReturning) {
      if (reached) {
        state_.returned_to_dock = true;
        goal_.reset();
        state_.goal_id = 0;
        if (auto look = StartLookAround()) return look;
        Transition(Phase::kFinished, "no reachable frontier left; back at the dock");
        return std::nullopt;
      }
      if (failed && ++dock_failures_ >= options_.dock_attempts) {
        goal_.reset();
        state_.goal_id = 0;
        Transition(Phase::kFinished, "no reachable frontier left; could not return to the dock (" + nav_message + ")");
        return std::nullopt;
      }
    }
    const bool looked = goal_ && goal_->look_around;
    goal_.reset();
    nav_.reset();
    state_.goal_id = 0;
    if (looked) {
      if (!look_headings_.empty()) return NextLookAround();
      if (state_.phase == Phase::kReturning) {
        Transition(Phase::kFinished, "no reachable frontier left; back at the dock");
        return std::nullopt;
      }
      // The start's look-around is over: exploration proper begins.
    }
  } else if (goal_ && goal_->look_around) {
    return std::nullopt;  // turning on the spot; proposals wait
  }

  switch (state_.phase) {
    case Phase::kWaiting: {
      if (have_map_ && pose_) {
        dock_ = *pose_;
        Transition(Phase::kExploring, "map and pose received");
        if (auto look = StartLookAround()) return look;
      } else if (state_.elapsed_s > options_.start_timeout_s) {
        Transition(Phase::kFailed, std::string("no ") + (have_map_ ? "pose" : "map") + " within " +
                                       std::to_string(options_.start_timeout_s).substr(0, 4) + " s");
      }
      return std::nullopt;
    }
    case Phase::kExploring: {
      if (consecutive_failures_ >= options_.max_consecutive_failures) {
        Transition(Phase::kFailed,
                   std::to_string(consecutive_failures_) + " goals failed in a row (last: " + nav_message + ")");
        return std::nullopt;
      }
      // The planners answer the previous cycle's request.
      if (!proposal_ || proposal_->cycle + 2 < state_.cycle) {
        state_.message = "waiting for the frontier planner";
        return std::nullopt;
      }
      if (!proposal_->valid) {
        ++no_frontier_;
        state_.message = proposal_->reason;
        if (no_frontier_ >= options_.no_frontier_cycles) {
          Transition(Phase::kReturning, proposal_->reason + " for " + std::to_string(no_frontier_) + " cycles");
          return Send(*dock_, options_.dock_tolerance_m, true);
        }
        return std::nullopt;
      }
      no_frontier_ = 0;
      const Pose2& t = proposal_->target;
      if (goal_ && std::hypot(goal_->target.x - t.x, goal_->target.y - t.y) <= options_.same_target_m) {
        return std::nullopt;  // keep going
      }
      char buf[160];
      std::snprintf(buf, sizeof buf, "frontier goal (%.2f, %.2f)%s", t.x, t.y,
                    failed ? (" after a failure: " + nav_message).c_str() : "");
      state_.message = buf;
      return Send(t, options_.goal_tolerance_m, false);
    }
    case Phase::kReturning: {
      if (!goal_) return Send(*dock_, options_.dock_tolerance_m, true);  // a failed attempt: again
      return std::nullopt;
    }
    case Phase::kFinished:
    case Phase::kFailed: break;
  }
  return std::nullopt;
}

}  // namespace ralc::explorer
