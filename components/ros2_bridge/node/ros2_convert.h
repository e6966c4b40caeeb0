#pragma once

// ralc messages as ROS 2 standard messages (idl/ros2/ros2_msgs.idl), field by field: what
// ralc_ros2_bridge publishes. No DDS here (only the generated types), so they are unit-tested directly.

#include <cstdint>
#include <string>

#include "components/pose_graph/core/se2.h"
#include "idl/ralc_msgs.h"
#include "ros2_msgs.h"

namespace ralc::ros2_bridge {

builtin_interfaces::msg::Time ToRosTime(std::int64_t stamp_ns);
geometry_msgs::msg::Pose ToRosPose(const pose_graph::Pose2& p);
geometry_msgs::msg::PoseStamped ToRosPoseStamped(std::int64_t stamp_ns, const std::string& frame,
                                                 const pose_graph::Pose2& p);
// `child` in `parent`: the transform ROS 2's tf2 expects (parent -> child).
geometry_msgs::msg::TransformStamped ToRosTransform(std::int64_t stamp_ns, const std::string& parent,
                                                    const std::string& child, const pose_graph::Pose2& p);
// The same cells (-1 unknown, 0..100), rows from the origin upwards, as ROS 2's map convention.
nav_msgs::msg::OccupancyGrid ToRosMap(const ralc_msgs::OccupancyGrid& m, const std::string& frame);
// The depth camera's row as a planar scan in `frame` (NaN rays stay NaN: no return).
sensor_msgs::msg::LaserScan ToRosScan(const ralc_msgs::DepthScan& m, const std::string& frame, float scan_time_s);
// The optimized keyframe poses, oldest first.
nav_msgs::msg::Path ToRosPath(const ralc_msgs::PoseGraph& m, const std::string& frame);
rosgraph_msgs::msg::Clock ToRosClock(std::int64_t sim_time_ns);

}  // namespace ralc::ros2_bridge
