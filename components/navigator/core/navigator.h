#pragma once

// The navigator: one goal at a time, from the goal to velocity commands. It plans on the inflated global
// map (A* on a grid::Costmap from the robot's cell to the goal's, shortened by line of sight), follows the
// shortened path with pure pursuit within the differential drive's limits, and guards the plan with what
// the map does not know yet: a reactive stop on the depth camera's returns, replanning when the map
// changes, stuck detection with a recovery (back up, turn back to the path, replan; what blocked the robot is
// remembered in the costmap for obstacle_memory_s), a per-goal timeout and a heartbeat from the goal source
// (no fresh heartbeat: no motion).
//
// Pure and deterministic: every input carries its time (nanoseconds on one clock, simulated or wall), and
// Step() is called at the control rate (20 Hz) with the time it runs at; no threads, no clocks, no I/O.
//
// Frames and units: the map, the robot's pose T_map_base and the goal are in the map frame; the base frame
// has x forward, y to the left, angles counter-clockwise in radians. A depth scan's rays are in the sensor
// frame, placed in the base frame by its mount. Lengths in metres, speeds in m/s and rad/s, option
// durations in seconds, times in nanoseconds.

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "components/common/core/clock.h"
#include "components/common/core/config.h"
#include "components/common/core/depth_row.h"
#include "components/grid/core/costmap.h"
#include "components/grid/core/occupancy_grid.h"
#include "components/pose_graph/core/se2.h"

namespace ralc::navigator {

using common::TimeNs;
using pose_graph::Pose2;

struct NavigatorOptions {
  grid::CostmapOptions costmap;      // the robot's disc, margin and clearance cost ("costmap")
  double max_speed_m_s = 0.3;        // forward speed limit (the robot never drives backwards but to recover)
  double max_turn_rad_s = 1.2;       // turn rate limit
  double max_accel_m_s2 = 0.5;       // on v, over each Step's dt; stops for safety (below) are immediate
  double lookahead_m = 0.35;         // pure pursuit's lookahead along the path
  double rotate_in_place_rad = 0.7;  // heading error to the lookahead point above which the robot turns on the spot
  double goal_tolerance_m = 0.2;     // used when a goal gives a tolerance of 0
  // Reactive stop: a depth return in the rectangle ahead of the robot (half-width robot radius + 0.02 m,
  // length robot radius + this, but no longer than the path left) clamps v to 0; the robot slows before
  // it so that it can stop in time.
  double stop_distance_m = 0.25;
  double replan_period_s = 2.0;      // replan at most this often when the map changed; at once when it blocks the path
  double stuck_timeout_s = 8.0;      // no progress of stuck_progress_m towards the goal in this long: recover
  double stuck_progress_m = 0.1;     // along the path
  int max_recoveries = 2;            // per goal; the next stuck or blocked spell fails the goal
  double goal_timeout_factor = 3.0;  // a goal fails after factor * (path length / max_speed) + 20 s
  double heartbeat_timeout_s = 3.0;  // no Heartbeat() in this long during a goal: stop, fail "source_silent"
  // At the goal's position, turn on the spot to the goal's heading (within heading_tolerance_rad) before
  // reporting it reached: an explorer's goal faces the frontier it was chosen for, and a forward-looking
  // camera only maps what it faces.
  bool align_heading = false;
  double heading_tolerance_rad = 0.3;
  // Obstacle memory: when the reactive stop holds the robot up long enough to start a recovery, the depth
  // returns ahead of it are marked occupied in the costmap it plans on, for this long (sim time; 0: off),
  // across goals. Without it the replan after the recovery took the same way into what the global map
  // does not show (a corner the map has a little off, a chair leg) until the goal failed, and the next.
  double obstacle_memory_s = 60.0;
  // Near-field guard: the depth camera is blind beside the robot's front (outside its field of view) and
  // right in front of it (inside its minimum range), where a disc that drives on an arc meets a corner
  // or a wall the map has a few centimetres off. Depth returns within near_field_range_m of the robot are
  // kept (map frame, placed by the pose when the scan was taken, one per 2 cm cell) until the robot is
  // 0.5 m farther away, a later ray passes through them, or near_field_memory_s (sim time; 0: off) go by.
  // A forward command whose arc over its stopping distance would bring the disc within 3 cm of one of
  // them, nearer than it is now, is slowed, down to a turn on the spot (safe for a disc), and held as the
  // reactive stop holds it (a recovery after a while); the recovery's back-up is checked against them.
  // Held by time alone the returns ran out while the robot waited in front of a corner, and it drove on.
  double near_field_memory_s = 30.0;
  double near_field_range_m = 0.8;
  // Teleoperation (`ralc teleop`): a velocity older than this (sim time) stops the robot; the operator's
  // tool repeats its command at 20 Hz.
  double teleop_timeout_s = 0.5;

  static const common::config::Schema<NavigatorOptions>& Schema();
};

enum class NavState { kIdle, kFollowing, kRecovering, kReached, kFailed, kCanceled };
enum class FailReason { kNone, kUnreachable, kBlocked, kTimeout, kStuck, kSourceSilent, kNoMap, kNoPose, kEstop };
// "idle", "following", ...; "none", "unreachable", "blocked", "timeout", "stuck", "source_silent", "no_map",
// "no_pose", "estop".
const char* ToString(NavState state);
const char* ToString(FailReason reason);

// The twist to send: forward speed (m/s) and turn rate (rad/s, counter-clockwise).
struct Command {
  double v = 0;
  double w = 0;
};

struct Status {
  std::uint64_t goal_id = 0;
  NavState state = NavState::kIdle;
  FailReason reason = FailReason::kNone;   // set with kFailed
  double distance_remaining_m = 0;         // along the path from the robot (straight line before a plan)
  std::uint32_t consecutive_failures = 0;  // failed goals in a row; a reached goal resets it
  // kUnreachable because no way leads from the robot: no path at all to the goal, or no traversable cell
  // near the robot (not when the goal's cell has no traversable cell near it).
  bool no_path_from_robot = false;
  bool estop = false;   // the e-stop is latched
  bool teleop = false;  // following teleop velocities
  // One line on the last state change (and on replans), e.g. "unreachable: no path from (1.00, 2.00) to
  // (5.00, 1.00) for goal 7".
  std::string message;
};

// One row of a depth camera (common::DepthRow) with the camera's mount; stamp_ns -1: taken now.
struct DepthScan : common::DepthRow {
  DepthScan() { stamp_ns = -1; }  // when it was taken (the near-field guard places it by the pose then)
  Pose2 mount;                    // T_base_sensor
};

class Navigator {
 public:
  explicit Navigator(const NavigatorOptions& options);

  // The global map (map frame). Rebuilds the costmap; when it blocks the remaining path the goal is
  // replanned at once, else at most every replan_period_s. A grid whose data does not match its size, or
  // whose resolution is not positive, is ignored (the message says so).
  void SetMap(const grid::OccupancyGrid& map_frame_grid, TimeNs now);
  // The robot's pose in the map frame, estimated for `stamp_ns` (-1: now). A pose received more than 1 s
  // ago counts as none. The stamps let the near-field guard place depth returns by the pose when they
  // were taken and check the robot where it is now: odometry arrives a tick or two after its stamp, in
  // which the robot drives up to 5 cm (the commands sent since are integrated over the difference).
  void SetPose(const Pose2& T_map_base, TimeNs now, TimeNs stamp_ns = -1);
  // Replaces any current goal (and counts as a heartbeat). tolerance_m <= 0: goal_tolerance_m. Re-sending
  // the current goal (same id and target, as a latched topic redelivers it) only counts as a heartbeat.
  void SetGoal(std::uint64_t goal_id, const Pose2& target, double tolerance_m, TimeNs now);
  // Stops and drops the current goal (state kCanceled); nothing when no goal is active.
  void Cancel(TimeNs now);
  // The latest depth scan; used by Step() while younger than 0.5 s.
  void SetDepth(const DepthScan& scan, TimeNs now);
  // The goal source is alive.
  void Heartbeat(TimeNs now);

  // E-stop (`ralc ctl estop`): latched until ClearEstop(). The robot stops at once (no deceleration
  // ramp), the current goal is canceled, teleop is dropped, and while it is latched every goal fails
  // ("estop") and teleop is refused.
  void Estop(const std::string& why);
  void ClearEstop(const std::string& why);
  bool estopped() const { return status_.estop; }
  // Teleoperation: drive (v, w) for teleop_timeout_s from `now`, within the limits (speed, turn rate,
  // acceleration; backwards at most half the speed). Going forward the reactive stop and the near-field
  // guard hold the robot as they hold a goal's motion; going backwards the costmap is checked behind it.
  // Drops the current goal (canceled). False, and ignored, while the e-stop is latched.
  bool Teleop(const Command& cmd, TimeNs now);

  // Called at the control rate; returns the velocity to send now (zero when idle, done or unsafe).
  Command Step(TimeNs now);

  const Status& status() const { return status_; }
  // Obstacle memory: remembered points (map frame) that blocked the robot, still in the costmap.
  std::size_t remembered_obstacles() const { return memory_.size(); }
  // Near-field guard: the returns it keeps (see near_field_memory_s).
  std::size_t near_field_points() const { return near_.size(); }
  // The current shortened path in the map frame, robot side first (for display); empty without a goal.
  const std::vector<std::pair<double, double>>& path() const { return path_; }
  const NavigatorOptions& options() const { return options_; }

 private:
  enum class RecoveryPhase { kBackUp, kRotate };

  bool Active() const { return status_.state == NavState::kFollowing || status_.state == NavState::kRecovering; }
  bool PoseFresh(TimeNs now) const;
  bool Plan(TimeNs now, const std::string& why);
  void Project();
  std::pair<double, double> PointAlongPath(double s) const;
  std::pair<double, double> LookaheadPoint() const;
  bool RemainingPathClear() const;
  Command Follow(TimeNs now, double dt);
  Command Recover(TimeNs now, double dt);
  void StartRecovery(FailReason cause, TimeNs now);
  void ResetProgress(TimeNs now);
  void Finish(NavState state, FailReason reason, std::string message);
  double LimitAccel(double v, double dt) const;
  double DistanceToTarget() const;

  // The costmap from the global map plus the remembered obstacles; drops the expired ones first.
  void RebuildCostmap(TimeNs now);
  void RememberObstaclesAhead(TimeNs now);
  // Whether backing up kBackUpCheck brings the robot's disc against an obstacle of the costmap, nearer than
  // it is now (the recovery's back-up: the camera cannot see behind).
  bool BackUpCollides() const;
  // The near-field guard: whether moving the disc `distance` along an arc of curvature k (base frame,
  // negative distance backwards) brings it within kCorridorExtra of a kept return, nearer than it is now.
  // Sets *what to the offending point when given.
  bool NearFieldCollides(const Pose2& from, double distance, double k, std::string* what = nullptr) const;
  void KeepNearField(TimeNs now);
  void ForgetSeenThrough(const DepthScan& scan, const Pose2& sensor);
  // The pose at time t: interpolated between received poses, or the newest one driven on by the commands
  // sent since its stamp.
  Pose2 PoseAt(TimeNs t) const;
  Command StepImpl(TimeNs now);
  Command TeleopStep(TimeNs now, double dt);
  // The reactive stop on the latest depth scan (younger than kMaxDepthAge): a return within the robot's
  // radius + `length` ahead, the scan aged by the distance driven since it was taken, holds the robot (true;
  // *what says what); else *v is lowered so that the robot can stop before it.
  bool ReactiveStop(TimeNs now, double length, double* v, std::string* what) const;
  // The distance the robot needs to stop from speed v: braking, one step's delay, the corridor's margin.
  double StoppingDistance(double v) const;

  NavigatorOptions options_;
  std::optional<grid::OccupancyGrid> map_;  // the global map as received
  std::optional<grid::Costmap> costmap_;
  grid::SearchWorkspace search_workspace_;  // A*'s storage, kept across plans
  struct Remembered {
    double x = 0, y = 0;  // map frame
    TimeNs stamp_ns = 0;
  };
  std::vector<Remembered> memory_;
  grid::OccupancyGrid remembered_map_;  // the map with memory_ marked occupied (RebuildCostmap's storage)
  std::unordered_map<std::uint64_t, Remembered> near_;  // the near-field guard's returns by 2 cm cell
  std::string blocked_by_;                              // what the reactive stop or the guard saw
  std::vector<std::pair<double, double>> scan_points_;  // the latest scan's returns near the robot (base frame)
  bool have_pose_ = false;
  Pose2 pose_;
  TimeNs pose_time_ = 0;   // when it was received
  TimeNs pose_stamp_ = 0;  // what time it is the pose of
  struct StampedPose {
    TimeNs t;
    Pose2 pose;
  };
  struct SentCommand {
    TimeNs t;
    Command cmd;
  };
  std::deque<StampedPose> pose_history_;  // the last kHistory seconds
  std::deque<SentCommand> sent_;          // the commands Step returned, the last kHistory seconds
  bool have_depth_ = false;
  std::optional<double> depth_ahead_m_;  // nearest return x (base frame) within the corridor's half-width
  TimeNs depth_time_ = 0;
  TimeNs heartbeat_ = 0;

  // The goal.
  Pose2 target_;
  double tolerance_m_ = 0;
  TimeNs goal_start_ = 0;
  std::optional<TimeNs> deadline_;
  double longest_path_m_ = 0;
  std::optional<TimeNs> waiting_since_;  // map or pose missing

  // The plan and the robot's progress along it.
  std::vector<std::pair<double, double>> path_;
  std::vector<double> cum_;    // arc length at each vertex
  bool goal_snapped_ = false;  // the goal cell was not traversable: the path ends at the nearest one that is
  std::size_t seg_ = 0;
  double proj_s_ = 0;       // arc length of the robot's projection on the path
  double remaining_m_ = 0;  // along the path from the projection, plus the distance to it
  TimeNs last_plan_ = 0;
  bool map_dirty_ = false;
  double best_remaining_m_ = 0;
  TimeNs best_time_ = 0;
  bool rotating_ = false;
  std::optional<TimeNs> blocked_since_;

  // Recovery.
  int recoveries_ = 0;
  FailReason recovery_cause_ = FailReason::kNone;
  RecoveryPhase phase_ = RecoveryPhase::kBackUp;
  TimeNs phase_start_ = 0;
  Pose2 recovery_start_;

  double last_v_ = 0;
  std::optional<TimeNs> last_step_;
  std::optional<Command> teleop_;  // the operator's latest velocity
  TimeNs teleop_time_ = 0;
  Status status_;
};

}  // namespace ralc::navigator
