#include "components/common/dds/message_checks.h"

#include <cmath>
#include <cstdint>
#include <set>
#include <string>
#include <string_view>

#include "components/grid/core/occupancy_grid.h"

namespace ralc::dds {
namespace {

// Sizes no ralc publisher comes near; beyond them a sample is garbage (or an attack on memory).
constexpr double kMaxCoordinateM = 1e6;                  // 1,000 km from the map origin
constexpr double kMaxSpeedMs = 20.0;                     // a home robot's twist
constexpr double kMaxTurnRadS = 50.0;                    // and turn rate (an IMU's gyro range: 2,000 deg/s is 35 rad/s)
constexpr double kMaxAccelMs2 = 1000.0;                  // 100 g
constexpr double kMaxAngleRad = 1000.0;                  // a heading (normalized ones are within pi)
constexpr std::size_t kMaxString = 64 * 1024;            // messages, names, paths
constexpr std::size_t kMaxRays = 100'000;                // one depth row
constexpr std::size_t kMaxFeatures = 100'000;            // one frame
constexpr std::size_t kMaxGraph = 10'000'000;            // nodes or edges of a pose graph
constexpr std::size_t kMaxList = 1'000'000;              // pairs, waypoints, regions, keyframe ids
constexpr std::uint64_t kMaxCells = 400'000'000;         // a grid (as floor plans: 1,000 km^2 at 5 cm)
constexpr std::size_t kMaxBlob = 1024u * 1024u * 1024u;  // a snapshot's state

// The first fault of a sample: each check is skipped once one failed.
class Checker {
 public:
  bool ok() const { return fault_.empty(); }
  std::string fault() const { return fault_; }

  Checker& Fail(std::string_view field, const std::string& what) {
    if (ok()) fault_ = std::string(field) + ": " + what;
    return *this;
  }
  Checker& Finite(double v, std::string_view field) {
    if (ok() && !std::isfinite(v)) Fail(field, std::isnan(v) ? "NaN" : "infinite");
    return *this;
  }
  Checker& NotNan(double v, std::string_view field) {
    if (ok() && std::isnan(v)) Fail(field, "NaN");
    return *this;
  }
  Checker& Within(double v, double lo, double hi, std::string_view field) {
    Finite(v, field);
    if (ok() && (v < lo || v > hi)) Fail(field, Number(v) + " outside [" + Number(lo) + ", " + Number(hi) + "]");
    return *this;
  }
  Checker& Positive(double v, std::string_view field) {
    Finite(v, field);
    if (ok() && !(v > 0)) Fail(field, Number(v) + " is not > 0");
    return *this;
  }
  Checker& Size(std::size_t n, std::size_t max, std::string_view field) {
    if (ok() && n > max) Fail(field, std::to_string(n) + " elements, more than " + std::to_string(max));
    return *this;
  }
  Checker& Text(const std::string& s, std::string_view field) { return Size(s.size(), kMaxString, field); }
  template <class E>
  Checker& Enum(E v, E last, std::string_view field) {
    if (ok() && static_cast<std::uint32_t>(v) > static_cast<std::uint32_t>(last)) {
      Fail(field, "unknown value " + std::to_string(static_cast<std::uint32_t>(v)));
    }
    return *this;
  }
  Checker& Id(std::uint64_t id, std::string_view field) {
    if (ok() && id == 0) Fail(field, "0 (ids start at 1)");
    return *this;
  }

  Checker& Header(const ralc_msgs::Header& h) { return Text(h.frame_id(), "header.frame_id"); }
  Checker& Position(double x, double y, std::string_view field) {
    Within(x, -kMaxCoordinateM, kMaxCoordinateM, field);
    return Within(y, -kMaxCoordinateM, kMaxCoordinateM, field);
  }
  Checker& Pose(const ralc_msgs::Pose2D& p, std::string_view field) {
    Position(p.x(), p.y(), field);
    // Headings are normalized by their publishers; 1e300 rad is finite but infinite as a float.
    return Within(p.yaw(), -kMaxAngleRad, kMaxAngleRad, field);
  }
  Checker& Twist(const ralc_msgs::Twist2D& t, std::string_view field) {
    Within(t.vx(), -kMaxSpeedMs, kMaxSpeedMs, field);
    Within(t.vy(), -kMaxSpeedMs, kMaxSpeedMs, field);
    return Within(t.wz(), -kMaxTurnRadS, kMaxTurnRadS, field);
  }
  Checker& Rect(const ralc_msgs::Rect2D& r, std::string_view field) {
    Position(r.min_x(), r.min_y(), field);
    Position(r.max_x(), r.max_y(), field);
    if (ok() && (r.min_x() > r.max_x() || r.min_y() > r.max_y())) Fail(field, "min above max");
    return *this;
  }
  template <std::size_t N>
  Checker& Matrix(const std::array<double, N>& a, std::string_view field) {
    for (double v : a) Finite(v, field);
    return *this;
  }
  Checker& Scan(const ralc_msgs::DepthScan& m, std::string_view field) {
    Finite(m.angle_min_rad(), field);
    Finite(m.angle_increment_rad(), field);
    Within(m.range_min_m(), 0, 1e4, field);
    Within(m.range_max_m(), 0, 1e4, field);
    Size(m.ranges().size(), kMaxRays, field);
    if (ok() && !m.ranges().empty() && m.angle_increment_rad() == 0) Fail(field, "angle increment 0");
    // NaN: below the minimum range; +inf: no return (REP 117). A finite range is a distance.
    for (const float r : m.ranges()) {
      if (!ok()) break;
      if (std::isnan(r) || r == std::numeric_limits<float>::infinity()) continue;
      Within(r, 0, 1e4, field);
    }
    return *this;
  }
  Checker& Features(const std::vector<ralc_msgs::FeatureObservation>& f, std::string_view field) {
    Size(f.size(), kMaxFeatures, field);
    for (const auto& o : f) {
      if (!ok()) break;
      Within(o.bearing_rad(), -M_PI, M_PI, field);
      Within(o.range_m(), 0, 1e4, field);
      Finite(o.response(), field);
    }
    return *this;
  }
  Checker& Grid(const ralc_msgs::OccupancyGrid& g, std::string_view field) {
    Header(g.header());
    Positive(g.resolution_m(), field);
    Within(g.resolution_m(), grid::kMinResolutionM, grid::kMaxResolutionM, field);
    Pose(g.origin(), field);
    const std::uint64_t cells = static_cast<std::uint64_t>(g.width()) * g.height();
    if (ok() && cells > kMaxCells) Fail(field, std::to_string(g.width()) + "x" + std::to_string(g.height()) + " cells");
    if (ok() && g.data().size() != cells) {
      Fail(field, std::to_string(g.data().size()) + " cells of data for " + std::to_string(g.width()) + "x" +
                      std::to_string(g.height()));
    }
    for (const std::int8_t v : g.data()) {
      if (!ok()) break;
      if (v < -1 || v > 100) Fail(field, "a cell of " + std::to_string(v) + " (-1 or 0..100)");
    }
    return *this;
  }
  Checker& Robot(const ralc_msgs::RobotAt& r, std::string_view field) {
    if (!r.known()) return *this;
    Pose(r.T_map_base(), field);
    Pose(r.T_odom_base(), field);
    Within(r.sigma_m(), 0, 1e6, field);
    return Within(r.sigma_rad(), 0, 1e6, field);
  }

 private:
  static std::string Number(double v) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%g", v);
    return buf;
  }
  std::string fault_;
};

}  // namespace

std::string CheckMessage(const ralc_msgs::DepthScan& m) {
  Checker c;
  c.Header(m.header()).Scan(m, "ranges");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::Imu& m) {
  Checker c;
  c.Header(m.header());
  for (const double w : m.angular_velocity()) c.Within(w, -kMaxTurnRadS, kMaxTurnRadS, "angular_velocity");
  for (const double a : m.linear_acceleration()) c.Within(a, -kMaxAccelMs2, kMaxAccelMs2, "linear_acceleration");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::WheelTicks& m) {
  Checker c;
  c.Header(m.header());
  if (m.ticks_per_revolution() == 0) c.Fail("ticks_per_revolution", "0");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::FeatureFrame& m) {
  Checker c;
  c.Header(m.header()).Features(m.observations(), "observations");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::PoseStamped2D& m) {
  Checker c;
  c.Header(m.header()).Pose(m.pose(), "pose");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::TwistStamped2D& m) {
  Checker c;
  c.Header(m.header()).Twist(m.twist(), "twist");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::Odometry& m) {
  Checker c;
  c.Header(m.header()).Text(m.child_frame_id(), "child_frame_id");
  c.Pose(m.pose().pose(), "pose").Matrix(m.pose().covariance(), "pose.covariance").Twist(m.twist(), "twist");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::Keyframe& m) {
  Checker c;
  c.Header(m.header()).Pose(m.T_odom_base(), "T_odom_base");
  if (m.has_odometry_edge()) {
    const auto& e = m.odometry_edge();
    c.Pose(e.delta(), "odometry_edge.delta").Matrix(e.information(), "odometry_edge.information");
    if (c.ok() && e.to_id() != m.keyframe_id()) c.Fail("odometry_edge.to_id", "not this keyframe");
    if (c.ok() && e.from_id() == e.to_id()) c.Fail("odometry_edge.from_id", "the keyframe itself");
  }
  c.Features(m.features(), "features");
  if (!m.depth().ranges().empty()) c.Scan(m.depth(), "depth");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::PoseGraph& m) {
  Checker c;
  c.Header(m.header()).Pose(m.T_map_odom(), "T_map_odom");
  c.Size(m.nodes().size(), kMaxGraph, "nodes").Size(m.edges().size(), kMaxGraph, "edges");
  std::set<std::uint64_t> ids;
  for (const auto& n : m.nodes()) {
    if (!c.ok()) break;
    c.Pose(n.T_map_base(), "nodes.T_map_base").Matrix(n.covariance(), "nodes.covariance");
    if (c.ok() && !ids.insert(n.id()).second) c.Fail("nodes.id", std::to_string(n.id()) + " twice");
  }
  for (const auto& e : m.edges()) {
    if (!c.ok()) break;
    c.Pose(e.measurement(), "edges.measurement").Matrix(e.information(), "edges.information");
    c.Enum(e.kind(), ralc_msgs::EDGE_PRIOR, "edges.kind");
    if (c.ok() && (ids.count(e.from_id()) == 0 || (e.kind() != ralc_msgs::EDGE_PRIOR && ids.count(e.to_id()) == 0))) {
      c.Fail("edges",
             std::to_string(e.from_id()) + " -> " + std::to_string(e.to_id()) + " names a node not in the graph");
    }
  }
  c.NotNan(m.stats().last_optimization_ms(), "stats").NotNan(m.stats().mean_optimization_ms(), "stats");
  c.NotNan(m.stats().chi2(), "stats.chi2");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::CovarianceRequest& m) {
  Checker c;
  c.Header(m.header()).Text(m.requester(), "requester");
  c.Size(m.pairs().size(), kMaxList, "pairs");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::CovarianceReply& m) {
  Checker c;
  c.Header(m.header()).Text(m.requester(), "requester");
  c.Size(m.covariances().size(), kMaxList, "covariances");
  for (const auto& j : m.covariances()) {
    if (!c.ok()) break;
    if (j.valid()) c.Matrix(j.covariance(), "covariances.covariance");
  }
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::MarginalizeRequest& m) {
  Checker c;
  c.Header(m.header()).Id(m.region_id(), "region_id").Rect(m.bounds(), "bounds");
  if (c.ok() && m.max_anchors() > 100'000) c.Fail("max_anchors", std::to_string(m.max_anchors()));
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::MarginalizeResult& m) {
  Checker c;
  c.Header(m.header()).Id(m.region_id(), "region_id").Text(m.message(), "message");
  c.NotNan(m.kld(), "kld").NotNan(m.marginalize_ms(), "marginalize_ms").NotNan(m.optimize_ms(), "optimize_ms");
  c.Size(m.anchor_ids().size(), kMaxList, "anchor_ids");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::OccupancyGrid& m) {
  Checker c;
  c.Grid(m, "grid");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::Submap& m) {
  Checker c;
  c.Header(m.header()).Grid(m.grid(), "grid");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::RegionArray& m) {
  Checker c;
  c.Header(m.header()).Size(m.regions().size(), kMaxList, "regions");
  std::set<std::uint32_t> ids;
  for (const auto& r : m.regions()) {
    if (!c.ok()) break;
    c.Id(r.id(), "regions.id").Rect(r.bounds(), "regions.bounds").Rect(r.reach(), "regions.reach");
    c.Enum(r.phase(), ralc_msgs::REGION_COMPLETED, "regions.phase");
    c.Size(r.keyframe_ids().size(), kMaxList, "regions.keyframe_ids")
        .Size(r.anchor_ids().size(), kMaxList, "regions.anchor_ids");
    if (c.ok() && !ids.insert(r.id()).second) c.Fail("regions.id", std::to_string(r.id()) + " twice");
  }
  if (c.ok() && m.active_region_id() != 0 && ids.count(m.active_region_id()) == 0) {
    c.Fail("active_region_id", std::to_string(m.active_region_id()) + " is not among the regions");
  }
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::PlannerProposal& m) {
  Checker c;
  c.Header(m.header()).Enum(m.planner(), ralc_msgs::PLANNER_OPERATOR, "planner").Text(m.reason(), "reason");
  if (m.valid()) c.Pose(m.target(), "target").Pose(m.place(), "place");
  c.Size(m.waypoints().size(), kMaxList, "waypoints");
  for (const auto& w : m.waypoints()) c.Pose(w, "waypoints");
  c.NotNan(m.cost(), "cost").NotNan(m.utility(), "utility");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::ExplorationGoal& m) {
  Checker c;
  c.Header(m.header()).Enum(m.source(), ralc_msgs::PLANNER_OPERATOR, "source");
  if (!m.cancel()) c.Pose(m.target(), "target");
  c.Size(m.waypoints().size(), kMaxList, "waypoints");
  for (const auto& w : m.waypoints()) c.Pose(w, "waypoints");
  c.Within(m.tolerance_m(), 0, 1e3, "tolerance_m");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::ControlCommand& m) {
  Checker c;
  c.Header(m.header()).Enum(m.kind(), ralc_msgs::CONTROL_TELEOP, "kind");
  c.Text(m.source(), "source");
  if (m.kind() == ralc_msgs::CONTROL_GOTO) c.Pose(m.target(), "target");
  if (m.kind() == ralc_msgs::CONTROL_TELEOP) c.Twist(m.twist(), "twist");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::ExplorationState& m) {
  Checker c;
  c.Header(m.header()).Enum(m.phase(), ralc_msgs::EXPLORATION_FAILED, "phase");
  c.Enum(m.active_planner(), ralc_msgs::PLANNER_OPERATOR, "active_planner");
  c.Enum(m.control(), ralc_msgs::CONTROL_MODE_ESTOP, "control");
  c.NotNan(m.explored_area_m2(), "explored_area_m2").NotNan(m.distance_travelled_m(), "distance_travelled_m");
  c.NotNan(m.elapsed_s(), "elapsed_s").Text(m.message(), "message").Text(m.control_message(), "control_message");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::NavigationStatus& m) {
  Checker c;
  c.Header(m.header()).Enum(m.state(), ralc_msgs::NAV_CANCELED, "state");
  c.Enum(m.failure(), ralc_msgs::NAV_FAILURE_ESTOP, "failure");
  c.NotNan(m.distance_remaining_m(), "distance_remaining_m");  // +inf: no path known
  c.Text(m.message(), "message").Text(m.control_message(), "control_message");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::SnapshotRequest& m) {
  Checker c;
  c.Header(m.header()).Enum(m.action(), ralc_msgs::SNAPSHOT_RESTORE, "action");
  c.Text(m.component_name(), "component_name").Size(m.state().size(), kMaxBlob, "state").Robot(m.robot(), "robot");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::SnapshotReply& m) {
  Checker c;
  c.Header(m.header()).Enum(m.action(), ralc_msgs::SNAPSHOT_RESTORE, "action");
  c.Text(m.component_name(), "component_name").Text(m.message(), "message").Size(m.state().size(), kMaxBlob, "state");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::CheckpointSave& m) {
  Checker c;
  c.Header(m.header()).Id(m.region_id(), "region_id");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::CheckpointRecover& m) {
  Checker c;
  c.Header(m.header()).Robot(m.robot(), "robot");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::CheckpointEvent& m) {
  Checker c;
  c.Header(m.header()).Enum(m.kind(), ralc_msgs::CHECKPOINT_RESTORE_FAILED, "kind");
  c.Text(m.path(), "path").Text(m.message(), "message");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::ComponentStatus& m) {
  Checker c;
  c.Header(m.header()).Text(m.name(), "name").Text(m.host(), "host").Text(m.message(), "message");
  c.Enum(m.state(), ralc_msgs::COMPONENT_STOPPED, "state").Enum(m.severity(), ralc_msgs::SEVERITY_FATAL, "severity");
  c.NotNan(m.uptime_s(), "uptime_s").Text(m.last_rejected(), "last_rejected");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::SimClock& m) {
  Checker c;
  if (m.sim_time_ns() < 0) c.Fail("sim_time_ns", "negative");
  c.NotNan(m.real_time_factor(), "real_time_factor").Size(m.watermarks().size(), 10'000, "watermarks");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::LockstepAck& m) {
  Checker c;
  c.Text(m.component_name(), "component_name").Size(m.published().size(), 10'000, "published");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::SimTeleport& m) {
  Checker c;
  c.Header(m.header());
  if (!m.to_dock()) c.Pose(m.pose(), "pose");
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::SimObstacle& m) {
  Checker c;
  c.Header(m.header()).Enum(m.action(), ralc_msgs::OBSTACLE_CLEAR, "action");
  if (m.action() == ralc_msgs::OBSTACLE_ADD) {
    c.Pose(m.pose(), "pose").Within(m.half_width_m(), 1e-3, 100, "half_width_m");
    c.Within(m.half_height_m(), 1e-3, 100, "half_height_m");
  }
  return c.fault();
}

std::string CheckMessage(const ralc_msgs::BenchPayload& m) {
  Checker c;
  c.Size(m.data().size(), kMaxBlob, "data");
  return c.fault();
}

std::string CheckStamp(const ralc_msgs::Header& h, common::TimeNs now, const common::topics::TopicInfo& topic) {
  const common::TimeNs t = h.stamp_ns();
  if (t < 0) return "header.stamp_ns: negative";
  if (topic.name == common::topics::kControlCommand.name || now <= 0) return "";
  // Unix-time stamps (wall clocks) and sim-time stamps (from 0) are not comparable: a component on wall
  // time reading the simulator's data (a free-running `ralc explore`) has nothing to check against.
  if ((t >= kUnixEpochSinceNs) != (now >= kUnixEpochSinceNs)) return "";
  if (t > now + kMaxStampAheadNs) {
    return "header.stamp_ns: " + std::to_string((t - now) / 1'000'000) + " ms ahead of this component's clock";
  }
  const bool fresh_only =
      topic.qos_profile == common::topics::kQosSensor || topic.qos_profile == common::topics::kQosCommand;
  if (fresh_only && t < now - kMaxFreshAgeNs) {
    return "header.stamp_ns: stale, " + std::to_string((now - t) / 1'000'000) + " ms old";
  }
  return "";
}

}  // namespace ralc::dds
