#include "components/grid/node/map_inputs.h"

#include <cmath>

namespace ralc::grid {

namespace {
bool Finite(const ralc_msgs::Pose2D& p) {
  return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.yaw());
}
}  // namespace

std::optional<OccupancyGrid> FromMsg(const ralc_msgs::OccupancyGrid& m) {
  const std::size_t cells = static_cast<std::size_t>(m.width()) * m.height();
  if (m.data().size() != cells || cells > 100'000'000 || !(m.resolution_m() > 0) || !Finite(m.origin())) {
    return std::nullopt;
  }
  OccupancyGrid g;
  g.resolution_m = m.resolution_m();
  g.width = static_cast<int>(m.width());
  g.height = static_cast<int>(m.height());
  g.origin_x = m.origin().x();
  g.origin_y = m.origin().y();
  g.data = m.data();
  return g;
}

void MapPose::OnOdometry(const ralc_msgs::Odometry& m) {
  const auto& p = m.pose().pose();
  if (!Finite(p)) return;
  T_odom_base_ = pose_graph::Pose2{p.x(), p.y(), p.yaw()};
  stamp_ns_ = m.header().stamp_ns();
}

void MapPose::OnPoseGraph(const ralc_msgs::PoseGraph& m) {
  if (m.nodes().empty() || !Finite(m.T_map_odom())) return;
  T_map_odom_ = pose_graph::Pose2{m.T_map_odom().x(), m.T_map_odom().y(), m.T_map_odom().yaw()};
}

std::optional<pose_graph::Pose2> MapPose::T_map_base() const {
  if (!T_odom_base_) return std::nullopt;
  return T_map_odom_ * *T_odom_base_;
}

}  // namespace ralc::grid
