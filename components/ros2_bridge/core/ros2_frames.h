#pragma once

// What ralc_ros2_bridge computes without middleware: ROS 2 stamps from nanoseconds, quaternions from a
// planar yaw, ROS 2 topic names ("rt/" + namespace + name, the rmw_fastrtps convention) and the checks
// ROS 2 applies to a namespace.

#include <cstdint>
#include <string>

namespace ralc::ros2_bridge {

// builtin_interfaces/Time: whole seconds (floor) and the nanoseconds past them (0..999999999).
struct Stamp {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
};
Stamp SplitStamp(std::int64_t ns);

// A rotation about z by `yaw` (radians) as a unit quaternion (x, y, z, w).
struct Quaternion {
  double x = 0, y = 0, z = 0, w = 1;
};
Quaternion YawToQuaternion(double yaw);
// The yaw of a quaternion (its rotation projected on the plane).
double QuaternionToYaw(const Quaternion& q);

// "rt/<ns>/<name>" (or "rt/<name>" for an empty namespace). `ns` may start or end with '/'. Throws
// std::invalid_argument for a namespace ROS 2 would refuse: other characters than letters, digits, '_'
// and '/', a token starting with a digit, or "//".
std::string Ros2TopicName(const std::string& ns, const std::string& name);

// sensor_msgs/LaserScan's angle_max for `count` rays from angle_min, angle_increment apart.
float LaserAngleMax(float angle_min, float angle_increment, std::size_t count);

}  // namespace ralc::ros2_bridge
