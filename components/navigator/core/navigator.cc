#include "components/navigator/core/navigator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace ralc::navigator {

using common::NsToSeconds;
using common::SecondsToNs;
using common::config::Range;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNominalDt = 0.05;         // s: the control period assumed for the first Step
constexpr double kMaxDt = 0.1;              // s: a late Step does not allow a larger speed change than this
constexpr double kMaxPoseAge = 1.0;         // s
constexpr double kMaxDepthAge = 0.5;        // s
constexpr double kWaitForInputs = 5.0;      // s: a goal waits this long for a map and a pose
constexpr double kStartSnap = 0.5;          // m: a robot in an inflated cell plans from a traversable one this near
constexpr double kMinStartArea = 0.1;       // m^2: ... from which at least this much can be reached, if there is one
constexpr double kGoalSnapExtra = 0.3;      // m: beyond the tolerance, for a goal in an inflated cell
constexpr double kCorridorExtra = 0.02;     // m: the stop corridor's half-width beyond the radius
constexpr double kBlockedRecovery = 3.0;    // s: blocked this long starts a recovery
constexpr double kBackUpDistance = 0.15;    // m
constexpr double kBackUpSpeed = 0.1;        // m/s
constexpr double kRotateTimeout = 3.0;      // s: the recovery's turn towards the path
constexpr double kAlignedRad = 0.15;        // the recovery's turn ends at this heading error
constexpr double kRotateGain = 2.0;         // w = gain * heading error when turning on the spot
constexpr double kApproachGain = 0.8;       // 1/s: v <= gain * remaining distance near the goal ...
constexpr double kMinApproachSpeed = 0.05;  // m/s: ... but not below this
constexpr double kTimeoutSlack = 20.0;      // s
constexpr double kSearchWindow = 1.0;       // m: the projection looks this far beyond the lookahead
constexpr double kChordExtra = 0.04;        // m: the lookahead chord keeps this beyond the lethal distance
constexpr double kTouchExtra = 0.04;        // m: the disc plus this from an occupied cell's centre touches it
constexpr double kBackUpCheck = 0.1;        // m: the back-up is checked against the map this far behind
constexpr double kMemoryRange = 1.5;        // m: returns kept from each scan for the obstacle memory
constexpr double kMemoryWidthExtra = 0.1;   // m: the remembered band is this much wider than the corridor
constexpr double kMemoryLengthExtra = 0.2;  // m: and this much longer
constexpr double kNearCell = 0.02;          // m: the near-field guard keeps one return per cell this size
constexpr double kNearStep = 0.01;          // m: its arcs are checked this finely
constexpr double kNearClear = 0.05;         // m: a ray this far past a kept return clears it ...
constexpr double kNearClearWidth = 0.03;    // m: ... if every ray passing within this of it does too
constexpr double kGuardClearance = 0.03;    // m: it keeps the disc this far from a return (Box2D's skin is 1 cm)
constexpr double kHistory = 2.0;            // s: poses and commands kept to place returns and predict the pose

std::string Point(double x, double y) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "(%.2f, %.2f)", x, y);
  return buf;
}

std::string Format(const char* fmt, double a) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, a);
  return buf;
}

double Clip(double v, double limit) { return std::clamp(v, -limit, limit); }

}  // namespace

const char* ToString(NavState state) {
  switch (state) {
    case NavState::kIdle: return "idle";
    case NavState::kFollowing: return "following";
    case NavState::kRecovering: return "recovering";
    case NavState::kReached: return "reached";
    case NavState::kFailed: return "failed";
    case NavState::kCanceled: return "canceled";
  }
  return "?";
}

const char* ToString(FailReason reason) {
  switch (reason) {
    case FailReason::kNone: return "none";
    case FailReason::kUnreachable: return "unreachable";
    case FailReason::kBlocked: return "blocked";
    case FailReason::kTimeout: return "timeout";
    case FailReason::kStuck: return "stuck";
    case FailReason::kSourceSilent: return "source_silent";
    case FailReason::kNoMap: return "no_map";
    case FailReason::kNoPose: return "no_pose";
    case FailReason::kEstop: return "estop";
  }
  return "?";
}

const common::config::Schema<NavigatorOptions>& NavigatorOptions::Schema() {
  static const auto schema =
      common::config::Schema<NavigatorOptions>()
          .Nested("costmap", &NavigatorOptions::costmap, grid::CostmapOptions::Schema(),
                  "inflation of the global map for planning")
          .Field("max_speed_m_s", &NavigatorOptions::max_speed_m_s, "forward speed limit", Range<double>{0.01, 2.0})
          .Field("max_turn_rad_s", &NavigatorOptions::max_turn_rad_s, "turn rate limit", Range<double>{0.05, 10.0})
          .Field("max_accel_m_s2", &NavigatorOptions::max_accel_m_s2, "forward acceleration limit",
                 Range<double>{0.01, 10.0})
          .Field("lookahead_m", &NavigatorOptions::lookahead_m, "pure pursuit lookahead along the path",
                 Range<double>{0.05, 5.0})
          .Field("rotate_in_place_rad", &NavigatorOptions::rotate_in_place_rad,
                 "heading error above which the robot turns on the spot", Range<double>{0.05, 3.14})
          .Field("goal_tolerance_m", &NavigatorOptions::goal_tolerance_m, "for goals that give none",
                 Range<double>{0.01, 5.0})
          .Field("stop_distance_m", &NavigatorOptions::stop_distance_m,
                 "reactive stop: a depth return this close ahead of the robot's front", Range<double>{0.0, 2.0})
          .Field("replan_period_s", &NavigatorOptions::replan_period_s,
                 "replan at most this often when the map changed", Range<double>{0.0, 600.0})
          .Field("stuck_timeout_s", &NavigatorOptions::stuck_timeout_s,
                 "no progress of stuck_progress_m in this long: recover", Range<double>{0.5, 600.0})
          .Field("stuck_progress_m", &NavigatorOptions::stuck_progress_m, "progress along the path that counts",
                 Range<double>{0.001, 10.0})
          .Field("max_recoveries", &NavigatorOptions::max_recoveries, "per goal, then it fails", Range<int>{0, 100})
          .Field("goal_timeout_factor", &NavigatorOptions::goal_timeout_factor,
                 "a goal fails after factor * path length / max speed + 20 s", Range<double>{1.0, 100.0})
          .Field("heartbeat_timeout_s", &NavigatorOptions::heartbeat_timeout_s,
                 "no heartbeat from the goal source in this long: stop and fail", Range<double>{0.05, 600.0})
          .Field("teleop_timeout_s", &NavigatorOptions::teleop_timeout_s,
                 "a teleop velocity older than this stops the robot (sim time)", Range<double>{0.05, 10.0})
          .Field("align_heading", &NavigatorOptions::align_heading,
                 "at the goal's position, turn to the goal's heading before reporting it reached")
          .Field("heading_tolerance_rad", &NavigatorOptions::heading_tolerance_rad, "for align_heading",
                 Range<double>{0.01, 3.2})
          .Field("obstacle_memory_s", &NavigatorOptions::obstacle_memory_s,
                 "what blocked the robot stays in its costmap this long (0: off)", Range<double>{0.0, 3600.0})
          .Field("near_field_memory_s", &NavigatorOptions::near_field_memory_s,
                 "depth returns near the robot kept this long against its camera's blind spots (0: off)",
                 Range<double>{0.0, 60.0})
          .Field("near_field_range_m", &NavigatorOptions::near_field_range_m,
                 "depth returns within this of the robot are kept", Range<double>{0.2, 3.0});
  return schema;
}

Navigator::Navigator(const NavigatorOptions& options) : options_(options) {}

// --- Inputs. -----------------------------------------------------------------------------------------

void Navigator::SetMap(const grid::OccupancyGrid& map_frame_grid, TimeNs now) {
  const auto& g = map_frame_grid;
  if (g.width <= 0 || g.height <= 0 || !(g.resolution_m > 0) ||
      g.data.size() != static_cast<std::size_t>(g.width) * static_cast<std::size_t>(g.height)) {
    status_.message = "ignored a malformed map (" + std::to_string(g.width) + " x " + std::to_string(g.height) +
                      " cells, " + std::to_string(g.data.size()) + " values)";
    return;
  }
  if (map_) {
    const auto& old = *map_;
    if (old.width == g.width && old.height == g.height && old.resolution_m == g.resolution_m &&
        old.origin_x == g.origin_x && old.origin_y == g.origin_y && old.data == g.data) {
      return;  // the same map again: nothing to replan
    }
  }
  map_ = g;
  RebuildCostmap(now);
  map_dirty_ = true;
  // A map that blocks the rest of the path: replan now (a recovery replans when it ends anyway).
  if (status_.state == NavState::kFollowing && !path_.empty() && PoseFresh(now)) {
    Project();
    if (!RemainingPathClear() && Plan(now, "the map update blocked the path")) ResetProgress(now);
  }
}

void Navigator::RebuildCostmap(TimeNs now) {
  if (!map_) return;
  const TimeNs keep = SecondsToNs(options_.obstacle_memory_s);
  memory_.erase(
      std::remove_if(memory_.begin(), memory_.end(), [&](const Remembered& r) { return now - r.stamp_ns > keep; }),
      memory_.end());
  // Rebuilt in the kept costmap's storage (no fresh megabytes per map update on a large map).
  if (!costmap_) costmap_.emplace();
  if (memory_.empty()) {
    costmap_->Assign(*map_, options_.costmap);
    return;
  }
  grid::OccupancyGrid& g = remembered_map_;
  g = *map_;
  for (const Remembered& r : memory_) {
    if (g.InBounds(g.Col(r.x), g.Row(r.y))) g.data[g.Index(g.Col(r.x), g.Row(r.y))] = 100;
  }
  costmap_->Assign(g, options_.costmap);
}

bool Navigator::BackUpCollides() const {
  if (!costmap_) return false;
  const auto& m = *costmap_;
  const double touch = options_.costmap.robot_radius_m + kTouchExtra;
  auto clearance_at = [&](double x, double y) {
    const int c = m.CellAt(x, y);
    return c < 0 ? kInf : m.Clearance(c);
  };
  const double start = clearance_at(pose_.x, pose_.y);
  const double bx = -std::cos(pose_.theta), by = -std::sin(pose_.theta);  // backwards
  constexpr double kStep = 0.02;                                          // m
  double x = pose_.x, y = pose_.y;
  for (double s = 0; s < kBackUpCheck; s += kStep) {
    x += kStep * bx;
    y += kStep * by;
    const double c = clearance_at(x, y);
    if (c < touch && c < start - 1e-3) return true;
  }
  return false;
}

void Navigator::RememberObstaclesAhead(TimeNs now) {
  if (options_.obstacle_memory_s <= 0 || !map_ || !have_depth_ || NsToSeconds(now - depth_time_) > kMaxDepthAge) {
    return;
  }
  // The returns in and around the stop corridor: what held the robot up.
  const double half_width = options_.costmap.robot_radius_m + kCorridorExtra + kMemoryWidthExtra;
  const double length = options_.costmap.robot_radius_m + options_.stop_distance_m + kMemoryLengthExtra;
  const double c = std::cos(pose_.theta), s = std::sin(pose_.theta);
  std::size_t added = 0;
  for (const auto& [x, y] : scan_points_) {
    if (x < 0 || x > length || std::abs(y) > half_width) continue;
    memory_.push_back({pose_.x + c * x - s * y, pose_.y + s * x + c * y, now});
    ++added;
  }
  // And the near-field guard's returns in front of the robot's centre, out of the camera's view now.
  for (const auto& [key, p] : near_) {
    const double dx = p.x - pose_.x, dy = p.y - pose_.y;
    if (c * dx + s * dy < 0 || std::hypot(dx, dy) > options_.costmap.robot_radius_m + kMemoryWidthExtra) continue;
    memory_.push_back({p.x, p.y, now});
    ++added;
  }
  if (added > 0) RebuildCostmap(now);
}

void Navigator::SetPose(const Pose2& T_map_base, TimeNs now, TimeNs stamp_ns) {
  if (!std::isfinite(T_map_base.x) || !std::isfinite(T_map_base.y) || !std::isfinite(T_map_base.theta)) return;
  pose_ = T_map_base;
  pose_time_ = now;
  pose_stamp_ = stamp_ns >= 0 ? stamp_ns : now;
  have_pose_ = true;
  // A newer estimate for the same or an earlier time (a pose graph update) replaces what it covers.
  while (!pose_history_.empty() && pose_history_.back().t >= pose_stamp_) pose_history_.pop_back();
  pose_history_.push_back({pose_stamp_, pose_});
  while (pose_history_.size() > 1 && NsToSeconds(pose_stamp_ - pose_history_.front().t) > kHistory) {
    pose_history_.pop_front();
  }
}

Pose2 Navigator::PoseAt(TimeNs t) const {
  if (pose_history_.empty()) return pose_;
  if (t <= pose_stamp_) {
    // Between two received poses (or the oldest kept).
    auto after = std::lower_bound(pose_history_.begin(), pose_history_.end(), t,
                                  [](const StampedPose& p, TimeNs x) { return p.t < x; });
    if (after == pose_history_.begin()) return after->pose;
    const auto before = std::prev(after);
    const double a =
        static_cast<double>(t - before->t) / static_cast<double>(std::max<TimeNs>(1, after->t - before->t));
    const Pose2& p = before->pose;
    const Pose2& q = after->pose;
    return Pose2{p.x + a * (q.x - p.x), p.y + a * (q.y - p.y),
                 pose_graph::WrapAngle(p.theta + a * pose_graph::WrapAngle(q.theta - p.theta))};
  }
  // Beyond the newest: drive it on by the commands sent since (each holds until the next).
  Pose2 p = pose_;
  TimeNs from = pose_stamp_;
  for (std::size_t i = 0; i < sent_.size() && from < t; ++i) {
    const TimeNs until = i + 1 < sent_.size() ? std::min(t, sent_[i + 1].t) : t;
    if (until <= from) continue;
    const double dt = NsToSeconds(until - from), v = sent_[i].cmd.v, w = sent_[i].cmd.w;
    const double th = p.theta + 0.5 * w * dt;  // midpoint heading: exact enough over a tick
    p.x += v * dt * std::cos(th);
    p.y += v * dt * std::sin(th);
    p.theta = pose_graph::WrapAngle(p.theta + w * dt);
    from = until;
  }
  return p;
}

void Navigator::SetGoal(std::uint64_t goal_id, const Pose2& target, double tolerance_m, TimeNs now) {
  heartbeat_ = std::max(heartbeat_, now);
  if (Active() && goal_id == status_.goal_id && std::abs(target.x - target_.x) < 1e-3 &&
      std::abs(target.y - target_.y) < 1e-3) {
    return;  // the current goal again
  }
  if (teleop_) {
    teleop_.reset();
    status_.teleop = false;
  }
  target_ = target;
  tolerance_m_ = tolerance_m > 0 ? tolerance_m : options_.goal_tolerance_m;
  goal_start_ = now;
  deadline_.reset();
  longest_path_m_ = 0;
  waiting_since_ = now;
  path_.clear();
  cum_.clear();
  goal_snapped_ = false;
  recoveries_ = 0;
  rotating_ = false;
  blocked_since_.reset();
  map_dirty_ = false;
  status_.goal_id = goal_id;
  status_.reason = FailReason::kNone;
  status_.state = NavState::kFollowing;
  if (status_.estop) {
    Finish(NavState::kFailed, FailReason::kEstop,
           "estop: the e-stop is latched, goal " + std::to_string(goal_id) + " refused");
    return;
  }
  if (!std::isfinite(target.x) || !std::isfinite(target.y)) {
    Finish(NavState::kFailed, FailReason::kUnreachable,
           "unreachable: the target of goal " + std::to_string(goal_id) + " is not a finite point");
    return;
  }
  status_.distance_remaining_m = have_pose_ ? DistanceToTarget() : 0;
  const std::string goal = "goal " + std::to_string(goal_id) + " to " + Point(target.x, target.y);
  if (!costmap_) {
    status_.message = goal + ": waiting for a map";
  } else if (!PoseFresh(now)) {
    status_.message = goal + ": waiting for a pose";
  } else {
    waiting_since_.reset();
    if (Plan(now, "new goal")) ResetProgress(now);
  }
}

void Navigator::Cancel(TimeNs /*now*/) {
  if (!Active()) return;
  std::string where = have_pose_ ? " at " + Point(pose_.x, pose_.y) : std::string();
  Finish(NavState::kCanceled, FailReason::kNone, "canceled goal " + std::to_string(status_.goal_id) + where);
}

void Navigator::SetDepth(const DepthScan& scan, TimeNs now) {
  // The returns in the base frame; the nearest ahead within the corridor's half-width. Rays behind the
  // robot's centre are ignored (the corridor starts there).
  const double half_width = options_.costmap.robot_radius_m + kCorridorExtra;
  const double c = std::cos(scan.mount.theta), s = std::sin(scan.mount.theta);
  std::optional<double> nearest;
  std::vector<std::pair<double, double>> returns;
  scan_points_.clear();
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    if (!std::isfinite(r) || r <= scan.range_min_m || (scan.range_max_m > 0 && r > scan.range_max_m)) continue;
    const double a = scan.angle_min_rad + static_cast<double>(i) * scan.angle_increment_rad;
    const double xs = r * std::cos(a), ys = r * std::sin(a);
    const double x = scan.mount.x + c * xs - s * ys, y = scan.mount.y + s * xs + c * ys;
    returns.emplace_back(x, y);
    if (x >= 0 && x <= kMemoryRange) scan_points_.emplace_back(x, y);
    if (x < 0 || std::abs(y) > half_width) continue;
    if (!nearest || x < *nearest) nearest = x;
  }
  depth_ahead_m_ = nearest;
  depth_time_ = now;
  have_depth_ = true;
  if (options_.near_field_memory_s > 0 && have_pose_) {
    const Pose2 at = PoseAt(scan.stamp_ns >= 0 ? scan.stamp_ns : now);  // where the robot was when it looked
    ForgetSeenThrough(scan, at * scan.mount);
    const double cb = std::cos(at.theta), sb = std::sin(at.theta);
    for (const auto& [x, y] : returns) {
      if (std::hypot(x, y) > options_.near_field_range_m) continue;
      const double mx = at.x + cb * x - sb * y, my = at.y + sb * x + cb * y;
      // Unsigned: a negative cell index shifted left is undefined (UBSan, under the sanitizer build).
      const auto col = static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(mx / kNearCell)));
      const auto row = static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(my / kNearCell)));
      const std::uint64_t key = (col << 32) ^ (row & 0xffffffffu);
      near_[key] = Remembered{mx, my, now};
    }
  }
  KeepNearField(now);
}

void Navigator::ForgetSeenThrough(const DepthScan& scan, const Pose2& sensor) {
  // Kept returns this scan's rays went past are gone: something moved. Every ray passing within
  // kNearClearWidth of the return must have gone past, not only the nearest one: at an obstacle's corner
  // the nearest ray may pass a few millimetres beside it (the rays' spacing, the poses' noise), and from a
  // camera level with the obstacle's side every ray beyond the corner grazes past it. Forgotten then (one
  // ray clear), the corner no longer holds back a disc whose front turns into it.
  if (scan.angle_increment_rad <= 0 || scan.ranges.empty()) return;
  const double cs = std::cos(sensor.theta), ss = std::sin(sensor.theta);
  const auto n = static_cast<double>(scan.ranges.size());
  for (auto it = near_.begin(); it != near_.end();) {
    const double dx = it->second.x - sensor.x, dy = it->second.y - sensor.y;
    const double xs = cs * dx + ss * dy, ys = -ss * dx + cs * dy;
    const double r = std::hypot(xs, ys);
    bool seen_through = false;
    if (r > scan.range_min_m + kNearClear && (scan.range_max_m <= 0 || r < scan.range_max_m)) {
      const double at = (std::atan2(ys, xs) - scan.angle_min_rad) / scan.angle_increment_rad;
      const double half = std::atan2(kNearClearWidth, r) / scan.angle_increment_rad;
      const double first = std::ceil(at - half), last = std::floor(at + half);
      // The band wholly in view (else part of it is unseen), with a ray in it (else none passed near).
      seen_through = first >= 0 && last < n && first <= last;
      for (double i = first; seen_through && i <= last; ++i) {
        const double ray = scan.ranges[static_cast<std::size_t>(i)];
        seen_through = !std::isnan(ray) && ray > r + kNearClear;  // +inf: no return within range; NaN proves nothing
      }
    }
    it = seen_through ? near_.erase(it) : std::next(it);
  }
}

void Navigator::KeepNearField(TimeNs now) {
  const TimeNs keep = SecondsToNs(options_.near_field_memory_s);
  const double range = options_.near_field_range_m + 0.5;  // the robot may move on a little before it is used
  for (auto it = near_.begin(); it != near_.end();) {
    const bool old = now - it->second.stamp_ns > keep;
    const bool far = have_pose_ && std::hypot(it->second.x - pose_.x, it->second.y - pose_.y) > range;
    it = old || far ? near_.erase(it) : std::next(it);
  }
}

bool Navigator::NearFieldCollides(const Pose2& from, double distance, double k, std::string* what) const {
  if (near_.empty() || distance == 0) return false;
  const double touch = options_.costmap.robot_radius_m + kGuardClearance;
  const double c = std::cos(from.theta), s = std::sin(from.theta);
  const int steps = std::max(1, static_cast<int>(std::ceil(std::abs(distance) / kNearStep)));
  for (const auto& [key, p] : near_) {
    const double dx = p.x - from.x, dy = p.y - from.y;
    const double px = c * dx + s * dy, py = -s * dx + c * dy;  // base frame
    const double d0 = std::hypot(px, py);
    if (d0 > touch + std::abs(distance)) continue;
    for (int i = 1; i <= steps; ++i) {
      const double l = distance * i / steps;
      // The disc's centre after driving l along the arc of curvature k from the base frame's origin.
      const double cx = std::abs(k) < 1e-6 ? l : std::sin(k * l) / k;
      const double cy = std::abs(k) < 1e-6 ? 0.0 : (1.0 - std::cos(k * l)) / k;
      const double d = std::hypot(px - cx, py - cy);
      if (d < touch && d < d0 - 1e-3) {
        if (what != nullptr)
          *what = "an obstacle " + Format("%.2f", d0) + " m away at " + Point(p.x, p.y) + " beside the arc";
        return true;
      }
    }
  }
  return false;
}

void Navigator::Heartbeat(TimeNs now) { heartbeat_ = std::max(heartbeat_, now); }

void Navigator::Estop(const std::string& why) {
  std::string message = "e-stop latched (" + why + ")";
  if (Active()) {
    message += ", canceled goal " + std::to_string(status_.goal_id);
    Finish(NavState::kCanceled, FailReason::kNone, message);
  }
  teleop_.reset();
  status_.teleop = false;
  last_v_ = 0;
  if (!status_.estop) status_.message = message;
  status_.estop = true;
}

void Navigator::ClearEstop(const std::string& why) {
  if (status_.estop) status_.message = "e-stop cleared (" + why + ")";
  status_.estop = false;
}

bool Navigator::Teleop(const Command& cmd, TimeNs now) {
  if (status_.estop) return false;
  if (Active()) {
    Finish(NavState::kCanceled, FailReason::kNone,
           "teleop took over: canceled goal " + std::to_string(status_.goal_id));
  }
  if (!teleop_) status_.message = "teleoperated";
  teleop_ = Command{std::isfinite(cmd.v) ? cmd.v : 0.0, std::isfinite(cmd.w) ? cmd.w : 0.0};
  teleop_time_ = now;
  status_.teleop = true;
  return true;
}

bool Navigator::PoseFresh(TimeNs now) const { return have_pose_ && NsToSeconds(now - pose_time_) <= kMaxPoseAge; }

double Navigator::DistanceToTarget() const { return std::hypot(target_.x - pose_.x, target_.y - pose_.y); }

// --- Planning. ---------------------------------------------------------------------------------------

bool Navigator::Plan(TimeNs now, const std::string& why) {
  const auto& m = *costmap_;
  const std::string id = " for goal " + std::to_string(status_.goal_id);
  const std::string from = Point(pose_.x, pose_.y), to = Point(target_.x, target_.y);
  auto fail = [&](const std::string& what, bool from_robot = false) {
    Finish(NavState::kFailed, FailReason::kUnreachable, "unreachable: " + what + id);
    status_.no_path_from_robot = from_robot;
    return false;
  };
  const double res = m.grid().resolution_m;
  int start = m.CellAt(pose_.x, pose_.y);
  if (start < 0) return fail("the robot at " + from + " is outside the map", true);
  {
    // Where the robot stands, or the nearest cell that leads somewhere: after a loop closure moved the
    // map, the robot can stand in inflation with a few traversable cells beside it that the inflation of
    // two walls left between them, and planning from one of those found no path to any goal (Explore-Bench
    // room_with_corner: 10 goals in a row, "0.0 m^2 reachable from the robot", the exploration failed).
    const int min_cells = std::max(2, static_cast<int>(std::ceil(kMinStartArea / (res * res))));
    const int leads = m.NearestTraversable(start, kStartSnap, min_cells);
    start = leads >= 0 ? leads : m.NearestTraversable(start, kStartSnap);
  }
  if (start < 0) return fail("no traversable cell within 0.5 m of the robot at " + from, true);
  const int goal_cell = m.CellAt(target_.x, target_.y);
  if (goal_cell < 0) return fail("the goal " + to + " is outside the map");
  const bool snapped = !m.Traversable(goal_cell);
  const int goal = snapped ? m.NearestTraversable(goal_cell, tolerance_m_ + kGoalSnapExtra) : goal_cell;
  if (goal < 0) {
    return fail("no traversable cell within " + Format("%.2f", tolerance_m_ + kGoalSnapExtra) + " m of the goal " + to);
  }
  grid::SearchStats search;
  const auto cells = grid::AStar(m, start, goal, &search, &search_workspace_);
  if (!cells) {
    // The search took in every cell the robot can reach: how much of the map it stands in says whether
    // the goal is shut off (a closed room) or the robot is (its map closed around it).
    return fail("no path from " + from + " to " + to + " (" + Format("%.1f", search.expanded * res * res) +
                    " m^2 reachable from the robot)",
                true);
  }

  path_ = grid::ShortenPath(m, cells->cells);
  if (!snapped) path_.back() = {target_.x, target_.y};  // the exact target, in the goal's cell
  if (path_.size() == 1) path_.insert(path_.begin(), {pose_.x, pose_.y});
  goal_snapped_ = snapped;
  cum_.assign(path_.size(), 0.0);
  for (std::size_t i = 1; i < path_.size(); ++i) {
    cum_[i] = cum_[i - 1] + std::hypot(path_[i].first - path_[i - 1].first, path_[i].second - path_[i - 1].second);
  }
  seg_ = 0;
  proj_s_ = 0;
  last_plan_ = now;
  map_dirty_ = false;
  Project();
  // The deadline follows the longest path planned for the goal, so that a detour forced by the map does
  // not time out while the time stays bounded.
  longest_path_m_ = std::max(longest_path_m_, cum_.back());
  deadline_ = goal_start_ +
              SecondsToNs(options_.goal_timeout_factor * longest_path_m_ / options_.max_speed_m_s + kTimeoutSlack);
  status_.state = NavState::kFollowing;
  status_.distance_remaining_m = remaining_m_;
  status_.message =
      "following" + id + " (" + why + "): " + Format("%.2f", cum_.back()) + " m, " + std::to_string(path_.size() - 1) +
      " segments from " + from + " to " + to +
      (snapped ? " (the goal cell is blocked: ending " +
                     Format("%.2f", std::hypot(path_.back().first - target_.x, path_.back().second - target_.y)) +
                     " m from it)"
               : std::string());
  return true;
}

void Navigator::Project() {
  // The path's point nearest the robot, searched forward from the current segment within a window, so that
  // a later part of the path passing close by (behind a wall) is not taken.
  const double window_end = proj_s_ + options_.lookahead_m + kSearchWindow;
  double best_d = kInf;
  std::size_t best_seg = seg_;
  double best_s = proj_s_;
  for (std::size_t i = seg_; i + 1 < path_.size() && cum_[i] <= window_end; ++i) {
    const auto [ax, ay] = path_[i];
    const auto [bx, by] = path_[i + 1];
    const double len = cum_[i + 1] - cum_[i];
    double t = 0;
    if (len > 1e-9) t = std::clamp(((pose_.x - ax) * (bx - ax) + (pose_.y - ay) * (by - ay)) / (len * len), 0.0, 1.0);
    const double d = std::hypot(pose_.x - (ax + t * (bx - ax)), pose_.y - (ay + t * (by - ay)));
    if (d < best_d - 1e-9) best_d = d, best_seg = i, best_s = cum_[i] + t * len;
  }
  if (best_d == kInf)
    best_d = path_.empty() ? 0 : std::hypot(pose_.x - path_.back().first, pose_.y - path_.back().second);
  seg_ = best_seg;
  proj_s_ = best_s;
  remaining_m_ = (cum_.empty() ? 0 : cum_.back() - proj_s_) + best_d;
}

std::pair<double, double> Navigator::PointAlongPath(double s) const {
  for (std::size_t i = seg_; i + 1 < path_.size(); ++i) {
    if (cum_[i + 1] >= s) {
      const double len = cum_[i + 1] - cum_[i];
      const double t = len > 1e-9 ? std::clamp((s - cum_[i]) / len, 0.0, 1.0) : 1.0;
      return {path_[i].first + t * (path_[i + 1].first - path_[i].first),
              path_[i].second + t * (path_[i + 1].second - path_[i].second)};
    }
  }
  return path_.back();
}

std::pair<double, double> Navigator::LookaheadPoint() const {
  // The point lookahead_m along the path, pulled in while the straight chord to it leaves the traversable
  // cells: pure pursuit cuts corners, and the shortened path's corners lie on the lethal boundary, so a
  // full lookahead around the end of a wall would steer the disc into it.
  // The chord must also keep kChordExtra beyond the lethal distance: the arc pure pursuit drives bulges
  // past its chord, and near furniture corners that bulge touched them.
  const auto& m = *costmap_;
  const int from = m.CellAt(pose_.x, pose_.y);
  const double keep = options_.costmap.robot_radius_m + options_.costmap.safety_margin_m + kChordExtra;
  auto chord_clear = [&](const std::pair<double, double>& to) {
    const double len = std::hypot(to.first - pose_.x, to.second - pose_.y);
    const double step = 0.5 * m.grid().resolution_m;
    const double here = m.Clearance(from);
    for (double t = 0; t <= len; t += step) {
      const double a = len > 0 ? t / len : 0;
      const int c = m.CellAt(pose_.x + a * (to.first - pose_.x), pose_.y + a * (to.second - pose_.y));
      // Where the robot already is closer (it starts inside the band), only getting closer counts.
      if (c < 0 || m.Clearance(c) < std::min(keep, here - 1e-3)) return false;
    }
    return true;
  };
  std::pair<double, double> point;
  for (const double f : {1.0, 0.75, 0.5, 0.3, 0.15}) {
    point = PointAlongPath(proj_s_ + f * options_.lookahead_m);
    const int to = m.CellAt(point.first, point.second);
    // A robot in an inflated cell (a map update) has no clear chord: follow the path as planned.
    if (from < 0 || to < 0 || !m.Traversable(from) || (m.LineOfSight(from, to) && chord_clear(point))) break;
  }
  return point;
}

bool Navigator::RemainingPathClear() const {
  const auto& m = *costmap_;
  // From the robot's projection to the next vertex (or the whole current segment, the same line the plan
  // checked), then vertex to vertex.
  const auto here = PointAlongPath(proj_s_);
  const int next = m.CellAt(path_[seg_ + 1].first, path_[seg_ + 1].second);
  if (next < 0) return false;
  int a = m.CellAt(here.first, here.second);
  if (a >= 0 && !m.Traversable(a)) a = m.NearestTraversable(a, kStartSnap);
  const int seg_start = m.CellAt(path_[seg_].first, path_[seg_].second);
  if (!((a >= 0 && m.LineOfSight(a, next)) || (seg_start >= 0 && m.LineOfSight(seg_start, next)))) return false;
  for (std::size_t i = seg_ + 1; i + 1 < path_.size(); ++i) {
    const int u = m.CellAt(path_[i].first, path_[i].second), v = m.CellAt(path_[i + 1].first, path_[i + 1].second);
    if (u < 0 || v < 0 || !m.LineOfSight(u, v)) return false;
  }
  return true;
}

// --- Control. ----------------------------------------------------------------------------------------

double Navigator::LimitAccel(double v, double dt) const {
  const double dv = options_.max_accel_m_s2 * dt;
  return std::clamp(v, last_v_ - dv, last_v_ + dv);
}

void Navigator::ResetProgress(TimeNs now) {
  best_remaining_m_ = remaining_m_;
  best_time_ = now;
  blocked_since_.reset();
}

void Navigator::Finish(NavState state, FailReason reason, std::string message) {
  status_.state = state;
  status_.reason = reason;
  status_.no_path_from_robot = false;
  status_.message = std::move(message);
  if (state == NavState::kFailed) ++status_.consecutive_failures;
  if (state == NavState::kReached) status_.consecutive_failures = 0;
  path_.clear();
  cum_.clear();
  blocked_since_.reset();
  waiting_since_.reset();
  rotating_ = false;
  last_v_ = 0;  // every end stops at once
}

Command Navigator::Step(TimeNs now) {
  const Command cmd = StepImpl(now);
  sent_.push_back({now, cmd});
  while (sent_.size() > 1 && NsToSeconds(now - sent_.front().t) > kHistory) sent_.pop_front();
  return cmd;
}

Command Navigator::StepImpl(TimeNs now) {
  const double dt = last_step_ ? std::clamp(NsToSeconds(now - *last_step_), 0.0, kMaxDt) : kNominalDt;
  last_step_ = now;
  if (status_.estop) {
    last_v_ = 0;
    return {};
  }
  if (teleop_) {
    if (NsToSeconds(now - teleop_time_) <= options_.teleop_timeout_s) return TeleopStep(now, dt);
    teleop_.reset();
    status_.teleop = false;
    status_.message = "teleop stopped: no command for " + Format("%.2f", NsToSeconds(now - teleop_time_)) + " s";
  }
  if (!Active()) {
    last_v_ = 0;
    return {};
  }
  const std::string id = " (goal " + std::to_string(status_.goal_id) + ")";
  const std::string where = have_pose_ ? " at " + Point(pose_.x, pose_.y) : std::string();

  // The goal source must be alive for the robot to move.
  if (NsToSeconds(now - heartbeat_) > options_.heartbeat_timeout_s) {
    Finish(NavState::kFailed, FailReason::kSourceSilent,
           "source_silent: no heartbeat for " + Format("%.1f", NsToSeconds(now - heartbeat_)) + " s, stopped" + where +
               id);
    return {};
  }
  if (deadline_ && now > *deadline_) {
    Finish(NavState::kFailed, FailReason::kTimeout,
           "timeout: not reached in " + Format("%.1f", NsToSeconds(*deadline_ - goal_start_)) + " s, " +
               Format("%.2f", remaining_m_) + " m left" + where + id);
    return {};
  }
  // Map and pose: wait for them (at rest), for a while.
  const bool map_ok = costmap_.has_value(), pose_ok = PoseFresh(now);
  if (!map_ok || !pose_ok) {
    if (!waiting_since_) {
      waiting_since_ = now;
      status_.message = std::string("waiting for ") + (map_ok ? "a pose" : "a map") + id;
    }
    if (NsToSeconds(now - *waiting_since_) > kWaitForInputs) {
      Finish(NavState::kFailed, map_ok ? FailReason::kNoPose : FailReason::kNoMap,
             std::string(map_ok ? "no_pose: no fresh pose" : "no_map: no map") + " for " +
                 Format("%.1f", kWaitForInputs) + " s" + id);
      return {};
    }
    last_v_ = 0;
    return {};
  }
  if (waiting_since_) {
    waiting_since_.reset();
    if (!path_.empty()) ResetProgress(now);  // time spent waiting at rest is no lack of progress
  }

  const double to_target = DistanceToTarget();
  auto reached = [&]() {
    const double heading_error = pose_graph::WrapAngle(target_.theta - pose_.theta);
    if (options_.align_heading && std::abs(heading_error) > options_.heading_tolerance_rad) {
      status_.message = "at goal " + std::to_string(status_.goal_id) + ": turning to its heading";
      last_v_ = 0;
      return Command{0.0, Clip(kRotateGain * heading_error, options_.max_turn_rad_s)};
    }
    Finish(NavState::kReached, FailReason::kNone,
           "reached goal " + std::to_string(status_.goal_id) + ": " + Format("%.2f", to_target) + " m from " +
               Point(target_.x, target_.y) + " after " + Format("%.1f", NsToSeconds(now - goal_start_)) + " s" +
               (to_target > tolerance_m_ ? " (the goal cell is blocked: as close as the map allows)" : ""));
    status_.distance_remaining_m = to_target;
    return Command{};
  };
  if (to_target <= tolerance_m_) return reached();
  if (path_.empty()) {
    if (!Plan(now, "new goal")) return {};
    ResetProgress(now);
  }
  Project();
  status_.distance_remaining_m = remaining_m_;
  // A goal in an inflated cell: the end of the path is as close as the map allows.
  if (goal_snapped_ &&
      std::hypot(pose_.x - path_.back().first, pose_.y - path_.back().second) <= std::min(tolerance_m_, 0.1)) {
    return reached();
  }
  if (status_.state == NavState::kRecovering) return Recover(now, dt);

  if (map_dirty_ && NsToSeconds(now - last_plan_) >= options_.replan_period_s) {
    if (!Plan(now, "replanned on the updated map")) return {};
  }
  if (remaining_m_ < best_remaining_m_ - options_.stuck_progress_m) {
    best_remaining_m_ = remaining_m_;
    best_time_ = now;
  }
  if (NsToSeconds(now - best_time_) > options_.stuck_timeout_s) {
    StartRecovery(FailReason::kStuck, now);
    return Active() ? Recover(now, dt) : Command{};
  }
  const Command c = Follow(now, dt);
  if (blocked_since_ && NsToSeconds(now - *blocked_since_) > kBlockedRecovery) {
    StartRecovery(FailReason::kBlocked, now);
    return Active() ? Recover(now, dt) : Command{};
  }
  return c;
}

Command Navigator::Follow(TimeNs now, double dt) {
  const auto [lx, ly] = LookaheadPoint();
  // The lookahead point in the base frame.
  const double c = std::cos(pose_.theta), s = std::sin(pose_.theta);
  const double xl = c * (lx - pose_.x) + s * (ly - pose_.y), yl = -s * (lx - pose_.x) + c * (ly - pose_.y);
  const double l2 = xl * xl + yl * yl;
  const double alpha = std::atan2(yl, xl);
  // Turn on the spot above the threshold, until the error is half of it (no chattering at the threshold).
  if (!rotating_ && std::abs(alpha) > options_.rotate_in_place_rad) rotating_ = true;
  if (rotating_ && std::abs(alpha) < 0.5 * options_.rotate_in_place_rad) rotating_ = false;
  const double w_spot = Clip(kRotateGain * alpha, options_.max_turn_rad_s);

  double v = 0, k = 0;
  if (!rotating_) {
    k = l2 > 1e-12 ? 2.0 * yl / l2 : 0.0;
    v = options_.max_speed_m_s * std::clamp(1.0 - 0.7 * std::abs(alpha) / options_.rotate_in_place_rad, 0.3, 1.0);
    v = std::min(v, std::max(kMinApproachSpeed, kApproachGain * remaining_m_));
    if (std::abs(k) * v > options_.max_turn_rad_s) v = options_.max_turn_rad_s / std::abs(k);
  }
  // The reactive stop: slow so that the robot can stop at the corridor's end, stop inside it. The corridor
  // ends where the robot's sweep does, at the end of the path (else a goal near a wall could never be
  // reached head-on; the costmap keeps the path's end radius + margin from what the map has). The scan is
  // aged by the distance driven since it was taken.
  bool blocked = ReactiveStop(now, std::min(options_.stop_distance_m, remaining_m_), &v, &blocked_by_);
  // The near-field guard: slower while the arc to a stop would touch a kept return; stopped when even
  // the slowest approach would.
  if (!blocked && v > 0) {
    std::string what;
    const Pose2 here = PoseAt(now);
    while (NearFieldCollides(here, StoppingDistance(v), k, &what)) {
      if (v <= kMinApproachSpeed) {
        blocked = true;
        blocked_by_ = what;
        break;
      }
      v = std::max(kMinApproachSpeed, 0.5 * v);
    }
  }

  Command cmd;
  if (blocked) {
    // Immediate: the base's own deceleration limit is all the braking there is.
    cmd.v = 0;
    cmd.w = w_spot;
    if (!rotating_ && !blocked_since_) {
      blocked_since_ = now;
      status_.message = blocked_by_ + ", robot at " + Point(pose_.x, pose_.y) + ": stopped (goal " +
                        std::to_string(status_.goal_id) + ")";
    }
  } else {
    blocked_since_.reset();
    cmd.v = LimitAccel(v, dt);
    cmd.w = rotating_ ? w_spot : Clip(cmd.v * k, options_.max_turn_rad_s);
  }
  if (rotating_) blocked_since_.reset();  // turning on the spot is not being held up
  last_v_ = cmd.v;
  return cmd;
}

bool Navigator::ReactiveStop(TimeNs now, double length, double* v, std::string* what) const {
  if (!have_depth_ || !depth_ahead_m_ || NsToSeconds(now - depth_time_) > kMaxDepthAge) return false;
  const double corridor = options_.costmap.robot_radius_m + length;
  const double gap = *depth_ahead_m_ - corridor - std::max(0.0, last_v_) * NsToSeconds(now - depth_time_);
  if (gap <= 0) {
    *what = "an obstacle " + Format("%.2f", *depth_ahead_m_) + " m ahead";
    return true;
  }
  *v = std::min(*v, std::sqrt(2.0 * options_.max_accel_m_s2 * gap));
  return false;
}

double Navigator::StoppingDistance(double v) const {
  return v * v / (2.0 * options_.max_accel_m_s2) + v * kMaxDt + kCorridorExtra;
}

Command Navigator::TeleopStep(TimeNs now, double dt) {
  double v = std::clamp(teleop_->v, -0.5 * options_.max_speed_m_s, options_.max_speed_m_s);
  const double w = Clip(teleop_->w, options_.max_turn_rad_s);
  std::string held;
  if (v > 0) {
    // What holds a goal's motion holds the operator's: the reactive stop's corridor (full length: there is no
    // path end to shorten it) and the near-field guard.
    if (!ReactiveStop(now, options_.stop_distance_m, &v, &held) && have_pose_) {
      NearFieldCollides(PoseAt(now), StoppingDistance(v), w / v, &held);  // sets `held` when it would touch
    }
  } else if (v < 0 && have_pose_ && BackUpCollides()) {
    held = "the map behind the robot";
  }
  Command cmd{0.0, w};
  if (held.empty()) {
    cmd.v = LimitAccel(v, dt);
    status_.message = "teleoperated";
  } else {
    status_.message = "teleoperated, held: " + held;  // immediate, as the reactive stop
  }
  last_v_ = cmd.v;
  return cmd;
}

// --- Recovery. ---------------------------------------------------------------------------------------

void Navigator::StartRecovery(FailReason cause, TimeNs now) {
  if (cause == FailReason::kBlocked) RememberObstaclesAhead(now);
  const std::string id = " (goal " + std::to_string(status_.goal_id) + ")";
  const std::string where = " at " + Point(pose_.x, pose_.y);
  if (recoveries_ >= options_.max_recoveries) {
    const std::string after = " after " + std::to_string(recoveries_) + " recoveries";
    if (cause == FailReason::kBlocked) {
      Finish(NavState::kFailed, FailReason::kBlocked, "blocked: " + blocked_by_ + where + after + id);
    } else {
      Finish(NavState::kFailed, FailReason::kStuck,
             "stuck: less than " + Format("%.2f", options_.stuck_progress_m) + " m of progress in " +
                 Format("%.1f", options_.stuck_timeout_s) + " s" + where + ", " + Format("%.2f", remaining_m_) +
                 " m left" + after + id);
    }
    return;
  }
  ++recoveries_;
  recovery_cause_ = cause;
  phase_ = RecoveryPhase::kBackUp;
  phase_start_ = now;
  recovery_start_ = pose_;
  rotating_ = false;
  blocked_since_.reset();
  status_.state = NavState::kRecovering;
  status_.message = "recovering (" + std::to_string(recoveries_) + "/" + std::to_string(options_.max_recoveries) +
                    ", " + ToString(cause) + ")" + where + ": backing up" + id;
}

Command Navigator::Recover(TimeNs now, double dt) {
  Command cmd;
  if (phase_ == RecoveryPhase::kBackUp) {
    // Slowly backwards (the depth camera does not see behind): kBackUpDistance, or give up after twice the
    // time it takes.
    const double moved = std::hypot(pose_.x - recovery_start_.x, pose_.y - recovery_start_.y);
    // Not into what the map has behind (the camera does not see there).
    if (moved < kBackUpDistance && NsToSeconds(now - phase_start_) < 2.0 * kBackUpDistance / kBackUpSpeed &&
        !BackUpCollides() && !NearFieldCollides(PoseAt(now), -kBackUpCheck, 0.0)) {
      cmd.v = LimitAccel(-kBackUpSpeed, dt);
      last_v_ = cmd.v;
      return cmd;
    }
    phase_ = RecoveryPhase::kRotate;
    phase_start_ = now;
  }
  // Turn towards the path's lookahead point for a while, then replan from where the robot is.
  const auto [lx, ly] = LookaheadPoint();
  const double alpha = pose_graph::WrapAngle(std::atan2(ly - pose_.y, lx - pose_.x) - pose_.theta);
  cmd.v = LimitAccel(0.0, dt);
  if (std::abs(alpha) > kAlignedRad && NsToSeconds(now - phase_start_) < kRotateTimeout) {
    cmd.w = Clip(kRotateGain * alpha, options_.max_turn_rad_s);
    last_v_ = cmd.v;
    return cmd;
  }
  const std::string why = "recovery " + std::to_string(recoveries_) + "/" + std::to_string(options_.max_recoveries) +
                          " from " + ToString(recovery_cause_) + " done";
  if (!Plan(now, why)) return {};
  ResetProgress(now);
  last_v_ = cmd.v;
  return cmd;
}

}  // namespace ralc::navigator
