#include "sim_bridge/node/conversions.h"

namespace ralc::sim {

ralc_msgs::Header MakeHeader(common::TimeNs stamp, const char* frame, std::uint64_t seq) {
  ralc_msgs::Header h;
  h.stamp_ns(stamp);
  h.frame_id(frame);
  h.seq(seq);
  return h;
}

ralc_msgs::Pose2D ToMsg(const Pose2& p) {
  ralc_msgs::Pose2D m;
  m.x(p.x);
  m.y(p.y);
  m.yaw(p.yaw);
  return m;
}

Pose2 FromMsg(const ralc_msgs::Pose2D& p) { return Pose2{p.x(), p.y(), p.yaw()}; }

ralc_msgs::DepthScan ToMsg(const DepthScanData& d, std::uint64_t seq) {
  ralc_msgs::DepthScan m;
  m.header(MakeHeader(d.stamp_ns, "depth", seq));
  m.angle_min_rad(d.angle_min_rad);
  m.angle_increment_rad(d.angle_increment_rad);
  m.range_min_m(d.range_min_m);
  m.range_max_m(d.range_max_m);
  m.ranges(d.ranges);
  return m;
}

ralc_msgs::Imu ToMsg(const ImuData& d, std::uint64_t seq) {
  ralc_msgs::Imu m;
  m.header(MakeHeader(d.stamp_ns, "imu", seq));
  for (int i = 0; i < 3; ++i) {
    m.angular_velocity()[i] = d.angular_velocity[i];
    m.linear_acceleration()[i] = d.linear_acceleration[i];
  }
  return m;
}

ralc_msgs::WheelTicks ToMsg(const WheelTicksData& d, std::uint64_t seq) {
  ralc_msgs::WheelTicks m;
  m.header(MakeHeader(d.stamp_ns, "base", seq));
  m.left_ticks(d.left_ticks);
  m.right_ticks(d.right_ticks);
  m.ticks_per_revolution(d.ticks_per_revolution);
  return m;
}

ralc_msgs::FeatureFrame ToMsg(const FeatureFrameData& d, std::uint64_t seq) {
  ralc_msgs::FeatureFrame m;
  m.header(MakeHeader(d.stamp_ns, "camera", seq));
  m.observations().reserve(d.observations.size());
  for (const auto& o : d.observations) {
    ralc_msgs::FeatureObservation x;
    x.descriptor_id(o.descriptor_id);
    x.bearing_rad(o.bearing_rad);
    x.range_m(o.range_m);
    x.response(o.response);
    m.observations().push_back(x);
  }
  return m;
}

ralc_msgs::PoseStamped2D ToMsg(const GroundTruthData& d, std::uint64_t seq) {
  ralc_msgs::PoseStamped2D m;
  m.header(MakeHeader(d.stamp_ns, "map", seq));
  m.pose(ToMsg(d.pose));
  return m;
}

}  // namespace ralc::sim
