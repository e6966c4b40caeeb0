#pragma once

// The navigator process: exploration/goal (latched; a new goal_id replaces the current goal),
// exploration/state (the goal source's heartbeat; a finished or failed exploration cancels),
// mapping/global_map, slam/odometry + slam/pose_graph (the pose in the map frame) and sensors/depth
// (reactive stop) in; control/cmd_vel at control_rate_hz and navigation/status (on change and every
// status_period_s) out. control/command in: the e-stop (latched here, where the velocities are made; an
// e-stop the explorer reports that this navigator did not handle, after a restart or a missed command,
// is latched too) and teleop velocities
// (followed when the explorer, if one is running, has handed control to that teleop session). A goal with
// `cancel` stops the current one; after the exploration's end only operator goals are taken.

#include <memory>
#include <vector>

#include "components/common/core/recent_ids.h"
#include "components/common/runtime/node_context.h"
#include "components/grid/node/map_inputs.h"
#include "components/navigator/core/navigator.h"

namespace ralc::navigator {

struct NavigatorNodeOptions {
  NavigatorOptions navigator;
  double control_rate_hz = 20.0;
  double status_period_s = 1.0;
  std::vector<double> depth_mount{0.12, 0.0, 0.0};  // depth camera in the base frame [x, y, yaw]

  static const common::config::Schema<NavigatorNodeOptions>& Schema();
};

class NavigatorNode : public runtime::Node {
 public:
  NavigatorNode(runtime::NodeContext& ctx, const NavigatorNodeOptions& options);
  ~NavigatorNode() override;

 private:
  void OnControl();
  void PublishStatus();
  void OnCommand(const ralc_msgs::ControlCommand& m);

  runtime::NodeContext& ctx_;
  NavigatorNodeOptions options_;
  Navigator navigator_;
  grid::MapPose pose_;
  std::uint64_t goal_id_ = 0;
  bool exploration_over_ = false;
  Status last_status_;
  common::TimeNs last_status_ns_ = -1;
  std::uint64_t cmd_seq_ = 0, status_seq_ = 0, goals_ = 0, reached_ = 0, failed_ = 0;
  std::unique_ptr<dds::Publisher<ralc_msgs::TwistStamped2D>> cmd_pub_;
  std::unique_ptr<dds::Publisher<ralc_msgs::NavigationStatus>> status_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::ExplorationGoal>> goal_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::ExplorationState>> state_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::OccupancyGrid>> map_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::Odometry>> odom_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::PoseGraph>> graph_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::DepthScan>> depth_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::ControlCommand>> command_sub_;
  // Operator control: the last command handled here, and the explorer's control as it last reported it.
  common::RecentIds handled_;  // control command ids acted on (and e-stops adopted from the explorer)
  std::uint64_t control_id_ = 0;
  std::uint64_t estop_id_ = 0;  // the command that latched the e-stop (0: not latched)
  bool control_accepted_ = false;
  std::string control_message_;
  common::TimeNs explorer_seen_ns_ = -1;
  ralc_msgs::ControlMode explorer_control_ = ralc_msgs::CONTROL_MODE_AUTO;
  std::uint64_t explorer_control_id_ = 0;
};

}  // namespace ralc::navigator
