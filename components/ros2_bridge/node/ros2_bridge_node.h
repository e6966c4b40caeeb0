#pragma once

// The ros2_bridge process: ralc's map, robot pose, depth scan, trajectory and goal also as ROS 2 standard
// messages on ROS 2 topic names (rt/map, rt/tf, rt/scan, ...; common/core/topics.h kRos2Topics), so that
// RViz2, Nav2's map tools or `ros2 topic echo` on the same domain see them, with no ROS installed here.
// One way only: nothing it receives from ROS 2 reaches ralc. Frames: map -> odom (the pose graph's
// T_map_odom), odom -> base_link (vio's odometry), base_link -> depth_camera (static, the depth mount).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "components/common/core/config.h"
#include "components/common/runtime/node_context.h"
#include "components/grid/node/map_inputs.h"
#include "idl/ros2_type_support.h"

namespace ralc::ros2_bridge {

struct Ros2BridgeOptions {
  std::string ros_namespace;  // between "rt/" and each name ("" : rt/map)
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  std::string scan_frame = "depth_camera";
  std::vector<double> depth_mount{0.12, 0.0, 0.0};  // base_link -> depth_camera: [x, y, yaw], as sensing's
  double tf_rate_hz = 20.0;                         // odom -> base_link and rt/robot_pose at most this often
  double scan_time_s = 0.1;                         // LaserScan.scan_time: the depth camera's period
  bool clock = true;                                // rt/clock from sim/clock (for use_sim_time)

  static const common::config::Schema<Ros2BridgeOptions>& Schema();
};

class Ros2BridgeNode : public runtime::Node {
 public:
  Ros2BridgeNode(runtime::NodeContext& ctx, const Ros2BridgeOptions& options);
  ~Ros2BridgeNode() override;

 private:
  common::topics::TopicInfo Named(const common::topics::TopicInfo& t);
  void PublishStatic();

  runtime::NodeContext& ctx_;
  Ros2BridgeOptions options_;
  std::vector<std::unique_ptr<std::string>> names_;  // storage of the namespaced topic names
  grid::MapPose pose_;
  std::optional<std::int64_t> last_tf_ns_;
  std::uint64_t maps_ = 0, scans_ = 0, tfs_ = 0, paths_ = 0, goals_ = 0, clocks_ = 0;

  std::unique_ptr<dds::Publisher<nav_msgs::msg::OccupancyGrid>> map_pub_;
  std::unique_ptr<dds::Publisher<sensor_msgs::msg::LaserScan>> scan_pub_;
  std::unique_ptr<dds::Publisher<tf2_msgs::msg::TFMessage>> tf_pub_, tf_static_pub_;
  std::unique_ptr<dds::Publisher<geometry_msgs::msg::PoseStamped>> pose_pub_, goal_pub_;
  std::unique_ptr<dds::Publisher<nav_msgs::msg::Path>> path_pub_;
  std::unique_ptr<dds::Publisher<rosgraph_msgs::msg::Clock>> clock_pub_;

  std::unique_ptr<dds::Subscriber<ralc_msgs::OccupancyGrid>> map_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::DepthScan>> scan_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::Odometry>> odom_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::PoseGraph>> graph_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::ExplorationGoal>> goal_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::SimClock>> clock_sub_;
};

}  // namespace ralc::ros2_bridge
