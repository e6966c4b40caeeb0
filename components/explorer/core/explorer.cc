#include "components/explorer/core/explorer.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace ralc::explorer {

using common::config::Range;

const common::config::Schema<ExplorerOptions>& ExplorerOptions::Schema() {
  static const auto schema =
      common::config::Schema<ExplorerOptions>()
          .Choice("method", &ExplorerOptions::method, "exploration method",
                  {"frontier", "ralc", "ralc-nomarg", "alcv2"})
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
          .Field("start_timeout_s", &ExplorerOptions::start_timeout_s,
                 "map and pose must arrive within this (of sim and of wall time)", Range<double>{0.1, 3600})
          .Field("look_around_steps", &ExplorerOptions::look_around_steps,
                 "turns on the spot at the dock at the start and the end, making one full turn (0: none)",
                 Range<int>{0, 16})
          .Field("alc_tolerance_m", &ExplorerOptions::alc_tolerance_m, "ALC targets", Range<double>{0.05, 5})
          .Field("pgs_tolerance_m", &ExplorerOptions::pgs_tolerance_m, "PGS hull vertices", Range<double>{0.05, 5})
          .Field("planner_timeout_cycles", &ExplorerOptions::planner_timeout_cycles,
                 "cycles without a fresh ALC or PGS proposal before that planner is taken as absent",
                 Range<int>{1, 1000})
          .Field("region_timeout_cycles", &ExplorerOptions::region_timeout_cycles,
                 "cycles between regions without the region manager opening one before the exploration fails",
                 Range<int>{1, 1000})
          .Field("recovery_after_failures", &ExplorerOptions::recovery_after_failures,
                 "goals failed in a row in discovery that start a recovery from the latest checkpoint (methods "
                 "with regions; 0: off)",
                 Range<int>{0, 1000})
          .Field("max_recoveries", &ExplorerOptions::max_recoveries, "recoveries before the exploration fails",
                 Range<int>{0, 100})
          .Field("recovery_timeout_cycles", &ExplorerOptions::recovery_timeout_cycles,
                 "cycles to wait for the restore before the exploration fails", Range<int>{1, 10000})
          .Field("resume", &ExplorerOptions::resume,
                 "start by restoring the latest checkpoint (ralc explore --resume; methods with regions)")
          .Field("return_wait_cycles", &ExplorerOptions::return_wait_cycles,
                 "cycles given to a return by hand (the simulator's teleport) before the restore",
                 Range<int>{1, 100000});
  return schema;
}

const char* ToString(Phase p) {
  switch (p) {
    case Phase::kWaiting: return "waiting";
    case Phase::kExploring: return "exploring";
    case Phase::kRefinement: return "refining";
    case Phase::kStabilizing: return "stabilizing";
    case Phase::kRecovering: return "recovering";
    case Phase::kReturning: return "returning";
    case Phase::kFinished: return "finished";
    case Phase::kFailed: return "failed";
  }
  return "?";
}

const char* ToString(Planner p) {
  switch (p) {
    case Planner::kNone: return "none";
    case Planner::kFrontier: return "frontier";
    case Planner::kAlc: return "alc";
    case Planner::kPgs: return "pgs";
    case Planner::kOperator: return "operator";
  }
  return "?";
}

const char* ToString(ControlMode m) {
  switch (m) {
    case ControlMode::kAuto: return "auto";
    case ControlMode::kPaused: return "paused";
    case ControlMode::kGoto: return "goto";
    case ControlMode::kTeleop: return "teleop";
    case ControlMode::kEstop: return "estop";
  }
  return "?";
}

Explorer::Explorer(const ExplorerOptions& options) : options_(options) {}

void Explorer::SetPose(const Pose2& T_map_base, TimeNs) { pose_ = T_map_base; }
void Explorer::SetMapReceived(TimeNs) { have_map_ = true; }
namespace {

// A planner's newest proposal (one for an older cycle, delivered late, does not replace it).
void KeepNewest(std::optional<PlannerProposal>& kept, const PlannerProposal& p) {
  if (!kept || p.cycle >= kept->cycle) kept = p;
}

}  // namespace

void Explorer::OnProposal(const PlannerProposal& p) { KeepNewest(proposal_, p); }
void Explorer::OnAlcProposal(const PlannerProposal& p) { KeepNewest(alc_, p); }
void Explorer::OnPgsProposal(const PlannerProposal& p) { KeepNewest(pgs_, p); }
void Explorer::SetActiveRegion(std::uint32_t id) { manager_region_ = id; }

Progress Explorer::progress() const { return Progress{completed_ids_, state_.region_tour_goals, dock_}; }

void Explorer::RestoreProgress(const Progress& p, const std::string& why) {
  if (!options_.regions()) throw std::logic_error("explorer: no regions to restore with method " + options_.method);
  if (state_.phase == Phase::kWaiting) throw std::logic_error("explorer: the exploration has not started");
  completed_ids_ = p.completed_ids;
  state_.completed_regions = static_cast<std::uint32_t>(p.completed_ids.size());
  state_.region_tour_goals = p.region_tour_goals;
  if (p.dock) dock_ = p.dock;
  goal_.reset();
  state_.goal_id = 0;
  state_.active_region = 0;
  manager_region_ = 0;
  tour_goals_ = 0;
  no_frontier_ = 0;
  between_regions_ = 0;
  consecutive_failures_ = 0;
  known_place_failures_ = 0;
  proposal_.reset();
  alc_.reset();
  pgs_.reset();
  look_after_restore_ = state_.phase == Phase::kRecovering;
  Transition(Phase::kExploring, why);
}
void Explorer::TakeOver(const Progress& p) {
  if (state_.phase == Phase::kWaiting) throw std::logic_error("explorer: the exploration has not started");
  if (p.dock) dock_ = p.dock;
  std::string why = "took over the running exploration";
  if (options_.regions() && !p.completed_ids.empty()) {
    completed_ids_ = p.completed_ids;
    state_.completed_regions = static_cast<std::uint32_t>(p.completed_ids.size());
    state_.region_tour_goals = p.region_tour_goals;
    state_.region_tour_goals.resize(p.completed_ids.size(), 0);
    why += " with " + std::to_string(p.completed_ids.size()) + " regions completed";
  }
  state_.message = why;
}

void Explorer::OnNavigation(const NavReport& r) {
  if (goal_ && r.goal_id == goal_->id) nav_ = r;
  if (operator_goal_ && r.goal_id == operator_goal_->id) operator_nav_ = r;
}

// --- Operator control. -------------------------------------------------------------------------------

void Explorer::Hold() {
  if (goal_ && !held_) held_ = goal_;
  goal_.reset();
  nav_.reset();
  operator_goal_.reset();
  operator_nav_.reset();
  state_.goal_id = 0;
}

Goal Explorer::CancelGoal() {
  Goal g;
  g.id = next_goal_id_++;
  g.target = pose_.value_or(Pose2{});
  g.cancel = true;
  return g;
}

ControlReply Explorer::Control(const ControlRequest& r) {
  using Kind = ControlRequest::Kind;
  ControlReply reply;
  const std::string by = r.source.empty() ? std::string() : " by " + r.source;
  auto accept = [&](std::string message) {
    reply.accepted = true;
    reply.message = std::move(message);
  };
  ControlMode& mode = state_.control;
  const bool over = state_.phase == Phase::kFinished || state_.phase == Phase::kFailed;
  if (mode == ControlMode::kEstop && r.kind != Kind::kEstop && r.kind != Kind::kEstopClear && r.kind != Kind::kPause) {
    reply.message = "refused: the e-stop is latched; clear it first (ralc ctl estop --clear)";
  } else {
    switch (r.kind) {
      case Kind::kEstop:
        Hold();
        reply.goal = CancelGoal();
        if (mode != ControlMode::kEstop) state_.estop_id = r.id;
        mode = ControlMode::kEstop;
        accept("e-stop latched" + by + ": nothing moves until it is cleared");
        break;
      case Kind::kEstopClear:
        if (mode != ControlMode::kEstop) {
          accept("no e-stop was latched");
        } else {
          mode = ControlMode::kPaused;
          state_.estop_id = 0;
          accept("e-stop cleared" + by + "; paused until resume");
        }
        break;
      case Kind::kPause:
        if (mode == ControlMode::kPaused || mode == ControlMode::kEstop) {
          accept(std::string("already ") + (mode == ControlMode::kEstop ? "stopped (e-stop)" : "paused"));
          break;
        }
        Hold();
        reply.goal = CancelGoal();
        mode = ControlMode::kPaused;
        accept("paused" + by + std::string(over ? " (the exploration is over)" : ""));
        break;
      case Kind::kResume: {
        if (mode == ControlMode::kAuto) {
          accept("not paused");
          break;
        }
        const bool stop = operator_goal_.has_value() || mode == ControlMode::kTeleop;
        operator_goal_.reset();
        operator_nav_.reset();
        mode = ControlMode::kAuto;
        if (held_ && !over) {
          // The same goal under a new id (the navigator's report for the old one is a cancel).
          goal_ = held_;
          goal_->id = next_goal_id_++;
          state_.goal_id = goal_->id;
          state_.active_planner = goal_->source;
          reply.goal = goal_;
        } else if (stop) {
          reply.goal = CancelGoal();
        }
        held_.reset();
        accept("resumed" + by + ": " +
               (over ? std::string("the exploration is over, nothing to do") : std::string(ToString(state_.phase))));
        break;
      }
      case Kind::kDock:
      case Kind::kGoto: {
        const bool to_dock = r.kind == Kind::kDock;
        if (to_dock && !dock_) {
          reply.message = "refused: no dock yet (the exploration has not started)";
          break;
        }
        Pose2 target = to_dock ? *dock_ : r.target;
        if (!std::isfinite(target.x) || !std::isfinite(target.y) || !std::isfinite(target.theta)) {
          reply.message = "refused: the target is not a finite pose";
          break;
        }
        if (!to_dock && !r.use_yaw) {
          target.theta = pose_ ? std::atan2(target.y - pose_->y, target.x - pose_->x) : 0.0;
        }
        Hold();
        mode = ControlMode::kGoto;
        operator_goal_ = Goal{next_goal_id_++, target, to_dock ? options_.dock_tolerance_m : options_.goal_tolerance_m,
                              to_dock,         false,  Planner::kOperator};
        state_.goal_id = operator_goal_->id;
        reply.goal = operator_goal_;
        char where[96];
        std::snprintf(where, sizeof(where), "(%.2f, %.2f)", target.x, target.y);
        accept(std::string(to_dock ? "docking" : "driving") + by + " to " + where + " (goal " +
               std::to_string(operator_goal_->id) + "); paused there until resume");
        break;
      }
      case Kind::kTeleop:
        if (mode == ControlMode::kTeleop) {
          accept("teleoperated" + by);
          break;
        }
        Hold();
        reply.goal = CancelGoal();
        mode = ControlMode::kTeleop;
        accept("teleoperated" + by + "; paused when it stops, until resume");
        break;
    }
  }
  state_.control_id = r.id;
  state_.control_accepted = reply.accepted;
  state_.control_message = reply.message;
  return reply;
}

std::optional<Goal> Explorer::Operated() {
  if (state_.control == ControlMode::kGoto && operator_nav_ && operator_nav_->outcome != NavOutcome::kActive) {
    const bool reached = operator_nav_->outcome == NavOutcome::kReached;
    state_.control_message += std::string("; ") + (reached ? "reached" : "failed") + ": " + operator_nav_->message;
    state_.control = ControlMode::kPaused;
    operator_goal_.reset();
    operator_nav_.reset();
    state_.goal_id = 0;
  }
  state_.message = std::string("operator control: ") + ToString(state_.control);
  return std::nullopt;
}

void Explorer::Transition(Phase to, const std::string& why) {
  state_.phase = to;
  state_.message = std::string("-> ") + ToString(to) + ": " + why;
  if (to == Phase::kFinished) state_.finished = true;
}

bool Explorer::Fresh(const std::optional<PlannerProposal>& p) const {
  // Answers the previous cycle's request (or a newer one), and was computed after the last outcome.
  return p && p->cycle + 2 >= state_.cycle && p->cycle >= outcome_cycle_;
}

std::optional<Goal> Explorer::Send(const Pose2& target, double tolerance, bool to_dock, bool look_around,
                                   Planner source) {
  goal_ = Goal{next_goal_id_++, target, tolerance, to_dock, look_around, source};
  state_.active_planner = source;
  if (source == Planner::kAlc) ++state_.alc_goals;
  if (source == Planner::kPgs) {
    ++state_.pgs_goals;
    ++(state_.phase == Phase::kStabilizing ? state_.global_tour_goals : tour_goals_);
  }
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

std::optional<Goal> Explorer::Cycle(TimeNs now, std::optional<double> wall_s) {
  if (!start_) start_ = now;
  ++state_.cycle;
  const bool ended = state_.phase == Phase::kFinished || state_.phase == Phase::kFailed;
  if (!ended) state_.elapsed_s = common::NsToSeconds(now - *start_);  // the exploration's duration
  state_.message.clear();
  if (state_.control != ControlMode::kAuto) return Operated();
  if (ended) return std::nullopt;

  // The outcome of the current goal.
  bool goal_done = !goal_.has_value();
  std::string nav_message;
  if (goal_ && nav_ && nav_->outcome != NavOutcome::kActive) {
    goal_done = true;
    nav_message = nav_->message;
    outcome_cycle_ = state_.cycle;
    const bool counts = !goal_->look_around && goal_->source != Planner::kAlc && goal_->source != Planner::kPgs;
    if (nav_->outcome == NavOutcome::kReached) {
      ++state_.goals_reached;
      if (counts) consecutive_failures_ = 0;
      if (!goal_->look_around) known_place_failures_ = 0;
    } else {
      ++state_.goals_failed;
      if (counts) ++consecutive_failures_;  // a turn, an ALC target or a hull vertex that failed is skipped
      // ... but a hull vertex or an ALC target is a keyframe's place, one the robot has been to (the
      // recovery's signal); and so is any goal the map closes the robot off from (no path at all from
      // where it stands: the map around it shut, a distortion or clutter).
      if (goal_->source == Planner::kPgs || goal_->source == Planner::kAlc || nav_->no_path_from_robot) {
        ++known_place_failures_;
      } else {
        known_place_failures_ = 0;
      }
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
        // The dock is a place the robot has been to: with a checkpoint to go back to, that is a failure
        // to recover from (the exploration is not over if the map shut the robot off).
        if (CanRecover()) return StartRecovery("the dock unreachable at the end (last: " + nav_message + ")");
        Transition(Phase::kFinished, "no reachable frontier left; could not return to the dock (" + nav_message + ")");
        return std::nullopt;
      }
    }
    const bool looked = goal_ && goal_->look_around;
    goal_.reset();
    nav_.reset();
    state_.goal_id = 0;
    state_.active_planner = Planner::kNone;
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
        if (options_.resume && options_.regions()) {
          // `ralc explore --resume`: the robot starts at the dock; the latest checkpoint is restored under
          // it (as a recovery's last step), then the turn at the dock and the next region.
          Transition(Phase::kRecovering, "map and pose received; resuming from the latest checkpoint");
          recovery_step_ = RecoveryStep::kRestoring;
          recovery_wait_ = 0;
          state_.returned_by_hand = true;  // at the dock, where the checkpoint's map began
          ++state_.restore_requests;
          return std::nullopt;
        }
        Transition(Phase::kExploring, "map and pose received");
        if (auto look = StartLookAround()) return look;
      } else if (state_.elapsed_s > options_.start_timeout_s && (!wall_s || *wall_s > options_.start_timeout_s)) {
        Transition(Phase::kFailed, std::string("no ") + (have_map_ ? "pose" : "map") + " within " +
                                       std::to_string(options_.start_timeout_s).substr(0, 4) + " s");
      }
      return std::nullopt;
    }
    case Phase::kExploring: return Discovery(failed, nav_message);
    case Phase::kRefinement: {
      if (auto r = MaybeRecover(nav_message)) return *r;
      bool over = false;
      auto g = Tour(state_.active_region, &over);
      if (over) {
        const std::uint32_t id = state_.active_region;
        ++state_.completed_regions;
        completed_ids_.push_back(id);
        state_.region_tour_goals.push_back(tour_goals_);
        tour_goals_ = 0;
        state_.active_region = 0;
        no_frontier_ = 0;
        between_regions_ = 0;
        Transition(Phase::kExploring, "region " + std::to_string(id) + " completed (" + pgs_reason_ + ")");
      }
      return g;
    }
    case Phase::kStabilizing: {
      if (auto r = MaybeRecover(nav_message)) return *r;
      bool over = false;
      auto g = Tour(0, &over);
      if (over) {
        Transition(Phase::kReturning, "global stabilization over (" + pgs_reason_ + ")");
        return Send(*dock_, options_.dock_tolerance_m, true);
      }
      return g;
    }
    case Phase::kRecovering: return Recovery(reached, failed, nav_message);
    case Phase::kReturning: {
      if (!goal_) return Send(*dock_, options_.dock_tolerance_m, true);  // a failed attempt: again
      return std::nullopt;
    }
    case Phase::kFinished:
    case Phase::kFailed: break;
  }
  return std::nullopt;
}

bool Explorer::CanRecover() const {
  // Off, or nothing to recover from (no checkpoint yet).
  return options_.regions() && options_.recovery_after_failures > 0 && state_.completed_regions > 0;
}

std::optional<std::optional<Goal>> Explorer::MaybeRecover(const std::string& nav_message) {
  if (!CanRecover()) return std::nullopt;
  // The paper's signal: places the robot has been to that it cannot reach any more. Frontier goals lie at
  // the edge of the unknown, where failures are part of exploring: they count only when so many failed in
  // a row that the exploration would fail otherwise (max_consecutive_failures).
  std::string why;
  if (known_place_failures_ >= options_.recovery_after_failures) {
    why = std::to_string(known_place_failures_) +
          " places the robot had been to unreachable in a row (last: " + nav_message + ")";
  } else if (consecutive_failures_ >= options_.max_consecutive_failures) {
    why = std::to_string(consecutive_failures_) + " goals failed in a row (last: " + nav_message + ")";
  } else {
    return std::nullopt;
  }
  return StartRecovery(why);
}

std::optional<Goal> Explorer::StartRecovery(const std::string& why) {
  if (static_cast<int>(state_.recoveries) >= options_.max_recoveries) {
    Transition(Phase::kFailed, why + " after " + std::to_string(state_.recoveries) + " recoveries");
    return std::nullopt;
  }
  ++state_.recoveries;
  state_.returned_by_hand = false;
  recovery_step_ = RecoveryStep::kToDock;
  recovery_wait_ = 0;
  dock_failures_ = 0;
  consecutive_failures_ = 0;
  known_place_failures_ = 0;
  goal_.reset();
  state_.goal_id = 0;
  Transition(Phase::kRecovering, why + ": back to the dock to resume from the checkpoint of region " +
                                     std::to_string(completed_ids_.empty() ? 0 : completed_ids_.back()));
  return Send(*dock_, options_.dock_tolerance_m, true);
}

std::optional<Goal> Explorer::Recovery(bool reached, bool failed, const std::string& nav_message) {
  switch (recovery_step_) {
    case RecoveryStep::kToDock:
      if (reached) {
        recovery_step_ = RecoveryStep::kRestoring;
        recovery_wait_ = 0;
        ++state_.restore_requests;
        state_.message = "at the dock: restoring the latest checkpoint";
        return std::nullopt;
      }
      if (failed) {
        if (++dock_failures_ < options_.dock_attempts) {
          state_.message = "the dock not reached (" + nav_message + "): again";
          return Send(*dock_, options_.dock_tolerance_m, true);
        }
        recovery_step_ = RecoveryStep::kAwaitReturn;
        recovery_wait_ = 0;
        ++state_.return_requests;
        state_.returned_by_hand = true;
        state_.message = "the dock cannot be reached (" + nav_message + "): to be returned by hand";
        return std::nullopt;
      }
      if (!goal_) return Send(*dock_, options_.dock_tolerance_m, true);
      state_.message = "driving back to the dock";
      return std::nullopt;
    case RecoveryStep::kAwaitReturn:
      if (++recovery_wait_ >= options_.return_wait_cycles) {
        recovery_step_ = RecoveryStep::kRestoring;
        recovery_wait_ = 0;
        ++state_.restore_requests;
        state_.message = "returned to the dock: restoring the latest checkpoint";
      } else {
        state_.message = "waiting to be returned to the dock";
      }
      return std::nullopt;
    case RecoveryStep::kRestoring:
      if (++recovery_wait_ > options_.recovery_timeout_cycles) {
        Transition(Phase::kFailed, "no checkpoint restored within " + std::to_string(options_.recovery_timeout_cycles) +
                                       " cycles (is the checkpointer running?)");
        return std::nullopt;
      }
      state_.message = "waiting for the checkpoint's restore";
      return std::nullopt;
  }
  return std::nullopt;
}

void Explorer::OnRestoreFailed(std::uint32_t id, const std::string& why) {
  if (state_.phase != Phase::kRecovering || id != state_.restore_requests) return;
  Transition(Phase::kFailed, "the checkpoint could not be restored: " + why);
}

std::optional<Goal> Explorer::Discovery(bool failed, const std::string& nav_message) {
  if (look_after_restore_) {
    // Back at the dock on a restored map: turn around once, so that the new keyframes close loops with
    // the dock's before anything else.
    look_after_restore_ = false;
    if (auto look = StartLookAround()) return look;
  }
  if (auto r = MaybeRecover(nav_message)) return *r;
  if (consecutive_failures_ >= options_.max_consecutive_failures) {
    Transition(Phase::kFailed,
               std::to_string(consecutive_failures_) + " goals failed in a row (last: " + nav_message + ")");
    return std::nullopt;
  }
  if (options_.regions()) {
    // The region manager's open region, unless this explorer completed it already (a stale array).
    std::uint32_t region = manager_region_;
    for (const std::uint32_t done : completed_ids_) region = region == done ? 0 : region;
    if (region != state_.active_region) {
      state_.active_region = region;
      no_frontier_ = 0;
      between_regions_ = 0;
      if (region != 0) state_.message = "region " + std::to_string(region) + ": discovery";
    }
  }
  // ALC first: an ALC goal is followed to its end; an active ALC target wins over the frontier.
  if (goal_ && goal_->source == Planner::kAlc) {
    state_.message = "driving to the ALC target";
    return std::nullopt;
  }
  const bool in_region = !options_.regions() || state_.active_region != 0;
  if (options_.alc() && in_region && Fresh(alc_) && alc_->valid && alc_->region_id == state_.active_region) {
    const Pose2& t = alc_->target;
    char buf[200];
    std::snprintf(buf, sizeof buf, "ALC goal (%.2f, %.2f), dU %.1f: %s", t.x, t.y, alc_->utility, alc_->reason.c_str());
    state_.message = buf;
    return Send(t, options_.alc_tolerance_m, false, false, Planner::kAlc);
  }
  // The frontier planner answers the previous cycle's request.
  if (!proposal_ || proposal_->cycle + 2 < state_.cycle) {
    state_.message = "waiting for the frontier planner";
    return std::nullopt;
  }
  if (options_.regions() && proposal_->region_id != state_.active_region) {
    state_.message = "waiting for the frontier planner's answer for region " + std::to_string(state_.active_region);
    return std::nullopt;
  }
  if (!proposal_->valid) {
    ++no_frontier_;
    state_.message = proposal_->reason;
    if (no_frontier_ < options_.no_frontier_cycles) return std::nullopt;
    const std::string why = proposal_->reason + " for " + std::to_string(no_frontier_) + " cycles";
    no_frontier_ = 0;
    pgs_wait_ = 0;
    if (options_.regions() && state_.active_region != 0) {
      goal_.reset();  // a frontier goal left over: the tour starts from here
      state_.goal_id = 0;
      Transition(Phase::kRefinement, "region " + std::to_string(state_.active_region) + ": " + why);
      return std::nullopt;
    }
    if (options_.alc()) {
      goal_.reset();
      state_.goal_id = 0;
      Transition(Phase::kStabilizing, why);
      return std::nullopt;
    }
    Transition(Phase::kReturning, why);
    return Send(*dock_, options_.dock_tolerance_m, true);
  }
  no_frontier_ = 0;
  if (options_.regions() && state_.active_region == 0) {
    // A frontier left outside the completed regions: the region manager opens the next region towards it.
    if (++between_regions_ > options_.region_timeout_cycles) {
      Transition(Phase::kFailed, "no region opened within " + std::to_string(options_.region_timeout_cycles) +
                                     " cycles (is the region manager running?)");
      return std::nullopt;
    }
    state_.message = "waiting for the next region";
    return std::nullopt;
  }
  const Pose2& t = proposal_->target;
  if (goal_ && std::hypot(goal_->target.x - t.x, goal_->target.y - t.y) <= options_.same_target_m) {
    return std::nullopt;  // keep going
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, "frontier goal (%.2f, %.2f)%s", t.x, t.y,
                failed ? (" after a failure: " + nav_message).c_str() : "");
  state_.message = buf;
  return Send(t, options_.goal_tolerance_m, false, false, Planner::kFrontier);
}

std::optional<Goal> Explorer::Tour(std::uint32_t region, bool* over) {
  *over = false;
  if (goal_ && goal_->source == Planner::kPgs) return std::nullopt;  // on the way to a hull vertex
  if (!Fresh(pgs_) || pgs_->region_id != region) {
    if (++pgs_wait_ > options_.planner_timeout_cycles) {
      pgs_reason_ = "no PGS proposal for " + std::to_string(pgs_wait_) + " cycles: tour skipped";
      *over = true;
    } else {
      state_.message = "waiting for the PGS planner";
    }
    return std::nullopt;
  }
  pgs_wait_ = 0;
  if (pgs_->done) {
    pgs_reason_ = pgs_->reason;
    *over = true;
    return std::nullopt;
  }
  if (!pgs_->valid) {
    state_.message = pgs_->reason;
    return std::nullopt;
  }
  state_.message = "PGS goal: " + pgs_->reason;
  return Send(pgs_->target, options_.pgs_tolerance_m, false, false, Planner::kPgs);
}

}  // namespace ralc::explorer
