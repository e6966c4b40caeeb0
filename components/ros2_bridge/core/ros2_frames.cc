#include "components/ros2_bridge/core/ros2_frames.h"

#include <cctype>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ralc::ros2_bridge {

Stamp SplitStamp(std::int64_t ns) {
  constexpr std::int64_t kNs = 1000000000;
  std::int64_t sec = ns / kNs, rest = ns % kNs;
  if (rest < 0) rest += kNs, --sec;  // floor, so that nanosec is never negative
  Stamp s;
  if (sec > std::numeric_limits<std::int32_t>::max()) return {std::numeric_limits<std::int32_t>::max(), 999999999u};
  if (sec < std::numeric_limits<std::int32_t>::min()) return {std::numeric_limits<std::int32_t>::min(), 0u};
  s.sec = static_cast<std::int32_t>(sec);
  s.nanosec = static_cast<std::uint32_t>(rest);
  return s;
}

Quaternion YawToQuaternion(double yaw) {
  Quaternion q;
  q.z = std::sin(0.5 * yaw);
  q.w = std::cos(0.5 * yaw);
  return q;
}

double QuaternionToYaw(const Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

std::string Ros2TopicName(const std::string& ns, const std::string& name) {
  std::string n = ns;
  while (!n.empty() && n.front() == '/') n.erase(n.begin());
  while (!n.empty() && n.back() == '/') n.pop_back();
  bool token_start = true;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(n[i]);
    if (c == '/') {
      if (token_start) throw std::invalid_argument("ROS 2 namespace '" + ns + "': empty token ('//')");
      token_start = true;
      continue;
    }
    if (!std::isalnum(c) && c != '_') {
      throw std::invalid_argument("ROS 2 namespace '" + ns + "': '" + std::string(1, n[i]) +
                                  "' is not allowed (letters, digits, '_' and '/')");
    }
    if (token_start && std::isdigit(c)) {
      throw std::invalid_argument("ROS 2 namespace '" + ns + "': a token must not start with a digit");
    }
    token_start = false;
  }
  return n.empty() ? "rt/" + name : "rt/" + n + "/" + name;
}

float LaserAngleMax(float angle_min, float angle_increment, std::size_t count) {
  return count == 0 ? angle_min : angle_min + angle_increment * static_cast<float>(count - 1);
}

}  // namespace ralc::ros2_bridge
