#include "components/ros2_bridge/node/ros2_convert.h"

#include <algorithm>
#include <vector>

#include "components/ros2_bridge/core/ros2_frames.h"

namespace ralc::ros2_bridge {

builtin_interfaces::msg::Time ToRosTime(std::int64_t stamp_ns) {
  const Stamp s = SplitStamp(stamp_ns);
  builtin_interfaces::msg::Time t;
  t.sec(s.sec);
  t.nanosec(s.nanosec);
  return t;
}

namespace {
geometry_msgs::msg::Quaternion RosQuaternion(double yaw) {
  const Quaternion q = YawToQuaternion(yaw);
  geometry_msgs::msg::Quaternion out;
  out.x(q.x);
  out.y(q.y);
  out.z(q.z);
  out.w(q.w);
  return out;
}

std_msgs::msg::Header RosHeader(std::int64_t stamp_ns, const std::string& frame) {
  std_msgs::msg::Header h;
  h.stamp(ToRosTime(stamp_ns));
  h.frame_id(frame);
  return h;
}
}  // namespace

geometry_msgs::msg::Pose ToRosPose(const pose_graph::Pose2& p) {
  geometry_msgs::msg::Pose out;
  out.position().x(p.x);
  out.position().y(p.y);
  out.position().z(0.0);
  out.orientation(RosQuaternion(p.theta));
  return out;
}

geometry_msgs::msg::PoseStamped ToRosPoseStamped(std::int64_t stamp_ns, const std::string& frame,
                                                 const pose_graph::Pose2& p) {
  geometry_msgs::msg::PoseStamped out;
  out.header(RosHeader(stamp_ns, frame));
  out.pose(ToRosPose(p));
  return out;
}

geometry_msgs::msg::TransformStamped ToRosTransform(std::int64_t stamp_ns, const std::string& parent,
                                                    const std::string& child, const pose_graph::Pose2& p) {
  geometry_msgs::msg::TransformStamped out;
  out.header(RosHeader(stamp_ns, parent));
  out.child_frame_id(child);
  out.transform().translation().x(p.x);
  out.transform().translation().y(p.y);
  out.transform().translation().z(0.0);
  out.transform().rotation(RosQuaternion(p.theta));
  return out;
}

nav_msgs::msg::OccupancyGrid ToRosMap(const ralc_msgs::OccupancyGrid& m, const std::string& frame) {
  nav_msgs::msg::OccupancyGrid out;
  out.header(RosHeader(m.header().stamp_ns(), frame));
  out.info().map_load_time(ToRosTime(m.header().stamp_ns()));
  out.info().resolution(m.resolution_m());
  out.info().width(m.width());
  out.info().height(m.height());
  out.info().origin(ToRosPose({m.origin().x(), m.origin().y(), m.origin().yaw()}));
  out.data(m.data());
  return out;
}

sensor_msgs::msg::LaserScan ToRosScan(const ralc_msgs::DepthScan& m, const std::string& frame, float scan_time_s) {
  sensor_msgs::msg::LaserScan out;
  out.header(RosHeader(m.header().stamp_ns(), frame));
  out.angle_min(m.angle_min_rad());
  out.angle_increment(m.angle_increment_rad());
  out.angle_max(LaserAngleMax(m.angle_min_rad(), m.angle_increment_rad(), m.ranges().size()));
  out.time_increment(0.0f);  // a depth camera's row: every ray at once
  out.scan_time(scan_time_s);
  out.range_min(m.range_min_m());
  out.range_max(m.range_max_m());
  out.ranges(m.ranges());
  return out;
}

nav_msgs::msg::Path ToRosPath(const ralc_msgs::PoseGraph& m, const std::string& frame) {
  std::vector<const ralc_msgs::PoseGraphNode*> nodes;
  for (const auto& n : m.nodes()) nodes.push_back(&n);
  std::sort(nodes.begin(), nodes.end(), [](const auto* a, const auto* b) { return a->id() < b->id(); });
  nav_msgs::msg::Path out;
  out.header(RosHeader(m.header().stamp_ns(), frame));
  out.poses().reserve(nodes.size());
  for (const auto* n : nodes) {
    out.poses().push_back(ToRosPoseStamped(m.header().stamp_ns(), frame,
                                           {n->T_map_base().x(), n->T_map_base().y(), n->T_map_base().yaw()}));
  }
  return out;
}

rosgraph_msgs::msg::Clock ToRosClock(std::int64_t sim_time_ns) {
  rosgraph_msgs::msg::Clock c;
  c.clock(ToRosTime(sim_time_ns));
  return c;
}

}  // namespace ralc::ros2_bridge
