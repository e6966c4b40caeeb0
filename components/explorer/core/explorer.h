#pragma once

// The explorer: the paper's flow chart (Fig. "Region Based Exploration Flow Chart"), one planning cycle per
// cycle_period_s of sim time, for four methods:
//
//   frontier:    plain frontier exploration (below);
//   ralc:        region by region: discovery (each cycle the ALC planner first: an active ALC target wins,
//                else the frontier planner's target inside the region), refinement when no frontier is left
//                in the region (the PGS planner's hull tour of the region), completed when the tour is
//                over (the region manager marginalizes; the checkpointer saves), the next region (the
//                region manager opens it towards the frontier the frontier planner picks outside every
//                completed region), and, when no frontier is left anywhere, global stabilization (the PGS
//                tour of the whole graph), the return to the dock, the end;
//   ralc-nomarg: ralc without marginalization (the region manager's option; the flow is the same);
//   alcv2:       no regions: ALC before frontier over the whole map, global stabilization when no
//                frontier is left, the return, the end.
//
// An ALC goal is followed until the navigator reports it (reached or failed): the closure is attempted
// there. ALC and PGS proposals computed before the outcome of the explorer's previous goal was known
// (an earlier cycle) are ignored, so a waypoint just reached is not sent again. Failed ALC and PGS
// goals are skipped by their planners and do not count towards max_consecutive_failures. Between
// regions the explorer waits for the region manager; without one for region_timeout_cycles it fails
// (the stack is missing the region manager).
//
// The plain frontier mode:
//
//   waiting  --map and pose-->  exploring  --no reachable frontier for no_frontier_cycles-->  returning
//   exploring: each cycle the frontier planner's proposal for the previous cycle is taken; a target
//              farther than same_target_m from the current goal replaces it (the planner's switch cost
//              already damps flip-flopping); a failed goal counts towards max_consecutive_failures (the
//              planner blacklists its target by itself);
//   returning: drive to the dock (where the robot was when the map appeared); reached -> finished.
//   look-around: at the dock, when the exploration starts and again when it is back, the robot turns on
//              the spot once around (look_around_steps goals at the dock's position, each a quarter turn
//              further for 4). The start's turn maps the robot's surroundings before the first frontier
//              is chosen; together the two give the pose graph keyframes at the dock in every direction,
//              so that the return closes the loop with the start whatever way the robot came back (an
//              exploration ends where it began; without the turns a corridor walked out southwards and
//              back westwards shared no view, and the whole run's drift stayed in the map). A failed
//              turn is skipped and counts as no failed goal.
//   failed:    no map or pose within start_timeout_s, too many failed goals in a row, or the dock
//              unreachable after dock_attempts tries (finished with returned_to_dock = false then).
//
// Pure logic: inputs and time come in, goals and the state go out; the node is a thin adapter.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "components/common/core/clock.h"
#include "components/common/core/config.h"
#include "components/pose_graph/core/se2.h"

namespace ralc::explorer {

using common::TimeNs;
using pose_graph::Pose2;

struct ExplorerOptions {
  std::string method = "frontier";  // frontier | ralc | ralc-nomarg | alcv2
  double cycle_period_s = 1.0;
  int no_frontier_cycles = 3;      // cycles in a row without a reachable frontier before returning
  double same_target_m = 0.6;      // a proposal this close to the current goal keeps the goal
  double goal_tolerance_m = 0.35;  // for frontier targets
  double dock_tolerance_m = 0.25;
  int max_consecutive_failures = 10;
  int dock_attempts = 3;
  double start_timeout_s = 30.0;    // sim time, and wall time when the node gives it (Cycle)
  int look_around_steps = 4;        // turns on the spot at the dock, at the start and at the end (0: none)
  double alc_tolerance_m = 0.3;     // ALC targets (the candidate keyframe's pose, heading included)
  double pgs_tolerance_m = 0.35;    // hull vertices
  int planner_timeout_cycles = 10;  // cycles without a fresh ALC/PGS proposal: that planner is taken as absent
  int region_timeout_cycles = 15;   // cycles between regions without one opening: failed
  // Exploration recovery (issue #8; methods with regions, once a region is completed and checkpointed):
  // this many places the robot has been to (PGS hull vertices and ALC targets: keyframes' poses)
  // unreachable in a row, in discovery or refinement, are a failure (navigation cannot reach what the map
  // has; any goal the map shuts the robot off from, no path at all, counts as such: no_path_from_robot), and so are
  // max_consecutive_failures goals of any kind failed in a row (other failed frontier goals, at the edge
  // of the unknown where failing is part of exploring, count only so); when the return to the dock at the
  // end fails too, the exploration is not over but recovers; the robot drives back to the dock (dock_attempts tries),
  // or, when it cannot, asks to be returned by hand (the simulator's teleport); then the latest checkpoint is restored
  // and exploration resumes from the region after it. 0: off (the failures count towards max_consecutive_failures).
  int recovery_after_failures = 3;
  int max_recoveries = 2;            // more failures than this end the exploration (failed)
  int recovery_timeout_cycles = 60;  // waiting for the restore: failed after this
  // Cycles given to a return by hand before the restore: the simulator's teleport takes one; on a robot,
  // the operator's time to carry it back.
  int return_wait_cycles = 3;
  // Start by restoring the latest checkpoint, the robot at the dock (`ralc explore --resume DIR`).
  bool resume = false;

  bool regions() const { return method == "ralc" || method == "ralc-nomarg"; }
  bool alc() const { return method != "frontier"; }

  static const common::config::Schema<ExplorerOptions>& Schema();
};

// kExploring is the discovery phase (of a region, or of the whole map); kRefinement the region's PGS
// tour; kStabilizing the global one.
enum class Phase { kWaiting, kExploring, kRefinement, kStabilizing, kRecovering, kReturning, kFinished, kFailed };
const char* ToString(Phase p);

enum class Planner { kNone, kFrontier, kAlc, kPgs, kOperator };
const char* ToString(Planner p);

// What a planner (frontier, ALC or PGS) proposed for one cycle.
struct PlannerProposal {
  std::uint32_t cycle = 0;
  bool valid = false;  // frontier: a target; ALC: active; PGS: a waypoint
  Pose2 target;
  std::string reason;
  std::uint32_t region_id = 0;  // the region it planned in (0: none)
  bool done = false;            // PGS: the tour is over
  double utility = 0;           // ALC: Delta U
};

enum class NavOutcome { kActive, kReached, kFailed, kCanceled };

struct NavReport {
  std::uint64_t goal_id = 0;
  NavOutcome outcome = NavOutcome::kActive;
  std::string message;
  // Failed with no way at all from where the robot stands (no path, no free cell near it): the map shuts
  // the robot off, which counts as a place it has been to out of reach (NavigationStatus.no_path_from_robot).
  bool no_path_from_robot = false;
};

struct Goal {
  std::uint64_t id = 0;
  Pose2 target;
  double tolerance_m = 0;
  bool to_dock = false;
  bool look_around = false;  // one of the turns on the spot at the dock
  Planner source = Planner::kNone;
  bool cancel = false;  // not a goal: the navigator stops and drops the one it has (the explorer paused)
};

// Operator control (`ralc ctl`, `ralc teleop`; docs/cli.md "Robot control"). The flow chart runs in
// kAuto only; in every other mode its goal is held (re-sent under a new id on resume), its phase, counters
// and timeouts stand still, and the planners' proposals are not taken.
//   pause:  -> kPaused; the navigator's goal is canceled.
//   resume: -> kAuto; the held goal is sent again.
//   goto / dock: -> kGoto, an operator goal (source kOperator; dock: the dock's pose); when the navigator
//           reports it reached or failed, -> kPaused (the robot waits there for resume).
//   teleop: -> kTeleop; the navigator follows the operator's velocities; paused when they stop.
//   estop:  -> kEstop (the navigator latches it too and holds the robot); every other command but pause
//           is refused until estop_clear, which leaves the explorer paused (resume is explicit).
// Commands are accepted in any phase; after the end there is no goal to hold (goto and dock still drive).
enum class ControlMode { kAuto, kPaused, kGoto, kTeleop, kEstop };
const char* ToString(ControlMode m);

struct ControlRequest {
  enum class Kind { kPause, kResume, kDock, kGoto, kEstop, kEstopClear, kTeleop };
  std::uint64_t id = 0;
  Kind kind = Kind::kPause;
  Pose2 target;          // goto (map frame)
  bool use_yaw = false;  // goto: else the goal faces the way from the robot to the target
  std::string source;    // who sent it, for the messages
};

struct ControlReply {
  bool accepted = false;
  std::string message;
  std::optional<Goal> goal;  // to send now: an operator goal, or a cancel
};

struct State {
  Phase phase = Phase::kWaiting;
  std::uint32_t cycle = 0;
  std::uint64_t goal_id = 0;  // current goal, 0 when none
  double elapsed_s = 0;       // since the start of the exploration
  std::uint32_t goals_sent = 0, goals_reached = 0, goals_failed = 0;
  bool finished = false;  // the exploration ran to its end (kFinished)
  bool returned_to_dock = false;
  Planner active_planner = Planner::kNone;  // of the current goal
  std::uint32_t active_region = 0;          // the region in discovery or refinement (0: none)
  std::uint32_t completed_regions = 0;
  std::uint32_t alc_goals = 0, pgs_goals = 0;
  std::vector<std::uint32_t> region_tour_goals;  // PGS goals of each completed region's refinement, in order
  std::uint32_t global_tour_goals = 0;           // of the global stabilization
  // Recovery: how many were started; the requests the node carries out when they grow (return the robot
  // to the dock by hand — the simulator's teleport —; restore the latest checkpoint with the robot at the
  // dock), the restore's id being restore_requests.
  std::uint32_t recoveries = 0, return_requests = 0, restore_requests = 0;
  bool returned_by_hand = false;  // in the current recovery
  std::string message;            // what happened in the last cycle
  // Operator control: the mode, and the last command handled (id, accepted, what happened; an operator
  // goal's outcome is appended when it comes).
  ControlMode control = ControlMode::kAuto;
  std::uint64_t control_id = 0;
  bool control_accepted = false;
  std::string control_message;
  std::uint64_t estop_id = 0;  // the request that latched the e-stop (0: not latched)
};

// What a checkpoint keeps of the explorer (issue #8): the completed regions and the dock. Counters and
// the cycle go on across a restore (the time spent is real; cycles only grow).
struct Progress {
  std::vector<std::uint32_t> completed_ids;      // in completion order
  std::vector<std::uint32_t> region_tour_goals;  // of each
  std::optional<Pose2> dock;
};

class Explorer {
 public:
  explicit Explorer(const ExplorerOptions& options);

  void SetPose(const Pose2& T_map_base, TimeNs now);
  void SetMapReceived(TimeNs now);
  void OnProposal(const PlannerProposal& p);  // the frontier planner's
  void OnAlcProposal(const PlannerProposal& p);
  void OnPgsProposal(const PlannerProposal& p);
  // The region manager's active region (0: none open).
  void SetActiveRegion(std::uint32_t id);
  void OnNavigation(const NavReport& r);
  // An operator's command (see ControlMode).
  ControlReply Control(const ControlRequest& r);

  // One planning cycle: returns a goal when a new one must be sent. The state (with the new cycle number,
  // which is also the planners' request for proposals) is then in state(). `wall_s`, when given: the
  // wall-clock seconds since the first cycle. The start waits start_timeout_s of both times: under
  // lockstep the simulation runs ahead of a discovery that takes long (DDS-Security across hosts).
  std::optional<Goal> Cycle(TimeNs now, std::optional<double> wall_s = std::nullopt);
  const State& state() const { return state_; }
  const std::optional<Goal>& goal() const { return goal_; }
  const std::optional<Pose2>& dock() const { return dock_; }

  Progress progress() const;
  // Back to the checkpoint's progress: the regions it completed are completed again, those after it are
  // forgotten, and the explorer is between regions in discovery (the region manager, restored from the
  // same checkpoint, opens the next one). Any goal is dropped. std::logic_error for a method without
  // regions or before the exploration started.
  void RestoreProgress(const Progress& p, const std::string& why);
  // A restarted explorer taking over a running exploration (docs/faults.md), once it started (map and
  // pose, as at any start; std::logic_error before): `p.dock` is the dock (where the exploration began)
  // and, with regions, the regions `p` names are completed (the region manager's: they are not explored
  // again; their tour goals as `p` gives them). Its clock (elapsed_s) counts from its own start.
  void TakeOver(const Progress& p);
  // The checkpointer's answer to restore request `id`: a failure ends the exploration (failed).
  void OnRestoreFailed(std::uint32_t id, const std::string& why);

 private:
  std::optional<Goal> Send(const Pose2& target, double tolerance, bool to_dock, bool look_around = false,
                           Planner source = Planner::kNone);
  std::optional<Goal> Discovery(bool failed, const std::string& nav_message);
  // Refinement (region > 0) or global stabilization (0): follow the PGS tour; nullopt and `over` when done.
  std::optional<Goal> Tour(std::uint32_t region, bool* over);
  bool Fresh(const std::optional<PlannerProposal>& p) const;
  // Queues the look-around's headings and sends the first (nullopt when look_around_steps is 0).
  // A recovery begins when enough goals failed (nullopt: none; else the goal to send, perhaps none).
  std::optional<std::optional<Goal>> MaybeRecover(const std::string& nav_message);
  bool CanRecover() const;
  std::optional<Goal> StartRecovery(const std::string& why);  // the goal to the dock (none: failed instead)
  std::optional<Goal> Recovery(bool reached, bool failed, const std::string& nav_message);
  std::optional<Goal> StartLookAround();
  std::optional<Goal> NextLookAround();
  void Transition(Phase to, const std::string& why);
  // Operator control: keeps the flow chart's goal for resume; a cancel goal for the navigator.
  void Hold();
  Goal CancelGoal();
  std::optional<Goal> Operated();  // a cycle in a mode other than kAuto

  ExplorerOptions options_;
  State state_;
  std::optional<TimeNs> start_;
  std::optional<Pose2> pose_, dock_;
  bool have_map_ = false;
  std::optional<PlannerProposal> proposal_;  // the frontier planner's
  std::optional<PlannerProposal> alc_, pgs_;
  std::uint32_t manager_region_ = 0;          // the region manager's active region
  std::vector<std::uint32_t> completed_ids_;  // regions this explorer completed
  std::uint32_t outcome_cycle_ = 0;           // the cycle the last goal's outcome was taken in
  int between_regions_ = 0, pgs_wait_ = 0;
  std::uint32_t tour_goals_ = 0;  // PGS goals of the region in refinement
  std::string pgs_reason_;        // how the last tour ended
  std::optional<NavReport> nav_;
  std::optional<Goal> goal_;
  std::uint64_t next_goal_id_ = 1;
  int no_frontier_ = 0, consecutive_failures_ = 0, dock_failures_ = 0;
  enum class RecoveryStep { kToDock, kAwaitReturn, kRestoring };
  RecoveryStep recovery_step_ = RecoveryStep::kToDock;
  int recovery_wait_ = 0;
  int known_place_failures_ = 0;  // hull vertices and ALC targets (keyframes' places) unreachable in a row
  bool look_after_restore_ = false;
  std::vector<double> look_headings_;  // the look-around's headings still to face, next last
  std::optional<Goal> held_;           // the flow chart's goal while the operator has control
  std::optional<Goal> operator_goal_;  // goto / dock
  std::optional<NavReport> operator_nav_;
};

}  // namespace ralc::explorer
