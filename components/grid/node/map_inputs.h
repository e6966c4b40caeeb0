#pragma once

// What every planning node reads from the SLAM side, from messages: the global map as a grid, and the
// robot's pose in the map frame (slam/odometry composed with the pose graph's T_map_odom).

#include <optional>

#include "components/common/core/clock.h"
#include "components/grid/core/occupancy_grid.h"
#include "components/pose_graph/core/se2.h"
#include "idl/ralc_msgs.h"

namespace ralc::grid {

// nullopt when the message is inconsistent (size, resolution, origin).
std::optional<OccupancyGrid> FromMsg(const ralc_msgs::OccupancyGrid& m);

// T_map_base = T_map_odom * T_odom_base; T_map_odom is the identity until the first pose graph.
class MapPose {
 public:
  void OnOdometry(const ralc_msgs::Odometry& m);
  void OnPoseGraph(const ralc_msgs::PoseGraph& m);
  // The newest pose, or nullopt before the first odometry.
  std::optional<pose_graph::Pose2> T_map_base() const;
  common::TimeNs stamp_ns() const { return stamp_ns_; }
  const pose_graph::Pose2& T_map_odom() const { return T_map_odom_; }
  const std::optional<pose_graph::Pose2>& T_odom_base() const { return T_odom_base_; }

 private:
  std::optional<pose_graph::Pose2> T_odom_base_;
  pose_graph::Pose2 T_map_odom_;
  common::TimeNs stamp_ns_ = 0;
};

}  // namespace ralc::grid
