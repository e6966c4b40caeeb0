#include "components/ros2_bridge/node/ros2_bridge_node.h"

#include "components/common/core/topics.h"
#include "components/ros2_bridge/core/ros2_frames.h"
#include "components/ros2_bridge/node/ros2_convert.h"

namespace ralc::ros2_bridge {

namespace topics = common::topics;
using common::config::Range;

const common::config::Schema<Ros2BridgeOptions>& Ros2BridgeOptions::Schema() {
  using O = Ros2BridgeOptions;
  static const auto schema =
      common::config::Schema<O>()
          .Field("namespace", &O::ros_namespace, "ROS 2 namespace of every topic (\"\": rt/map, \"r1\": rt/r1/map)")
          .Field("map_frame", &O::map_frame, "frame of the map, the trajectory and the goal")
          .Field("odom_frame", &O::odom_frame, "odometry frame (map -> odom from the pose graph)")
          .Field("base_frame", &O::base_frame, "robot frame (odom -> base from vio)")
          .Field("scan_frame", &O::scan_frame, "frame of rt/scan (base -> scan is static: depth_mount)")
          .Field("depth_mount", &O::depth_mount, "the depth camera in the base frame: [x, y, yaw]")
          .Field("tf_rate_hz", &O::tf_rate_hz, "odom -> base and rt/robot_pose at most this often",
                 Range<double>{0.1, 1000.0})
          .Field("scan_time_s", &O::scan_time_s, "LaserScan.scan_time", Range<double>{0.0, 10.0})
          .Field("clock", &O::clock, "publish rt/clock from sim/clock (ROS 2 use_sim_time)")
          .Check([](const O& o) -> std::optional<common::config::Violation> {
            if (o.depth_mount.size() != 3) return common::config::Violation{"depth_mount", "expected [x, y, yaw]"};
            try {
              Ros2TopicName(o.ros_namespace, "map");
            } catch (const std::invalid_argument& e) {
              return common::config::Violation{"namespace", e.what()};
            }
            return std::nullopt;
          });
  return schema;
}

topics::TopicInfo Ros2BridgeNode::Named(const topics::TopicInfo& t) {
  // kRos2Topics' names are "rt/<name>"; the namespace goes between.
  names_.push_back(std::make_unique<std::string>(Ros2TopicName(options_.ros_namespace, std::string(t.name.substr(3)))));
  return topics::TopicInfo{*names_.back(), t.type, t.qos_profile, t.rate};
}

Ros2BridgeNode::Ros2BridgeNode(runtime::NodeContext& ctx, const Ros2BridgeOptions& options)
    : ctx_(ctx), options_(options) {
  map_pub_ = ctx_.Advertise<nav_msgs::msg::OccupancyGrid>(Named(topics::kRos2Map));
  scan_pub_ = ctx_.Advertise<sensor_msgs::msg::LaserScan>(Named(topics::kRos2Scan));
  tf_pub_ = ctx_.Advertise<tf2_msgs::msg::TFMessage>(Named(topics::kRos2Tf));
  tf_static_pub_ = ctx_.Advertise<tf2_msgs::msg::TFMessage>(Named(topics::kRos2TfStatic));
  pose_pub_ = ctx_.Advertise<geometry_msgs::msg::PoseStamped>(Named(topics::kRos2RobotPose));
  path_pub_ = ctx_.Advertise<nav_msgs::msg::Path>(Named(topics::kRos2Trajectory));
  goal_pub_ = ctx_.Advertise<geometry_msgs::msg::PoseStamped>(Named(topics::kRos2Goal));
  if (options_.clock) clock_pub_ = ctx_.Advertise<rosgraph_msgs::msg::Clock>(Named(topics::kRos2Clock));
  PublishStatic();

  map_sub_ = ctx_.Subscribe<ralc_msgs::OccupancyGrid>(topics::kGlobalMap, [this](const ralc_msgs::OccupancyGrid& m) {
    map_pub_->Write(ToRosMap(m, options_.map_frame));
    ++maps_;
  });
  scan_sub_ = ctx_.Subscribe<ralc_msgs::DepthScan>(topics::kDepth, [this](const ralc_msgs::DepthScan& m) {
    scan_pub_->Write(ToRosScan(m, options_.scan_frame, static_cast<float>(options_.scan_time_s)));
    ++scans_;
  });
  odom_sub_ = ctx_.Subscribe<ralc_msgs::Odometry>(topics::kOdometry, [this](const ralc_msgs::Odometry& m) {
    pose_.OnOdometry(m);
    const std::int64_t t = m.header().stamp_ns();
    // At most tf_rate_hz; a stamp that went back (a simulator restarted, a run resumed) starts over.
    if (last_tf_ns_ && t >= *last_tf_ns_ && t - *last_tf_ns_ < static_cast<std::int64_t>(1e9 / options_.tf_rate_hz))
      return;
    last_tf_ns_ = t;
    tf2_msgs::msg::TFMessage tf;
    tf.transforms().push_back(ToRosTransform(t, options_.odom_frame, options_.base_frame, *pose_.T_odom_base()));
    tf_pub_->Write(tf);
    if (const auto p = pose_.T_map_base()) pose_pub_->Write(ToRosPoseStamped(t, options_.map_frame, *p));
    ++tfs_;
  });
  graph_sub_ = ctx_.Subscribe<ralc_msgs::PoseGraph>(topics::kPoseGraph, [this](const ralc_msgs::PoseGraph& m) {
    pose_.OnPoseGraph(m);
    tf2_msgs::msg::TFMessage tf;
    tf.transforms().push_back(
        ToRosTransform(m.header().stamp_ns(), options_.map_frame, options_.odom_frame, pose_.T_map_odom()));
    tf_pub_->Write(tf);
    path_pub_->Write(ToRosPath(m, options_.map_frame));
    ++paths_;
  });
  goal_sub_ = ctx_.Subscribe<ralc_msgs::ExplorationGoal>(topics::kGoal, [this](const ralc_msgs::ExplorationGoal& m) {
    if (m.cancel()) return;  // not a goal: the explorer paused
    goal_pub_->Write(ToRosPoseStamped(m.header().stamp_ns(), options_.map_frame,
                                      {m.target().x(), m.target().y(), m.target().yaw()}));
    ++goals_;
  });
  if (options_.clock) {
    clock_sub_ = ctx_.Subscribe<ralc_msgs::SimClock>(topics::kSimClock, [this](const ralc_msgs::SimClock& m) {
      clock_pub_->Write(ToRosClock(m.sim_time_ns()));
      ++clocks_;
    });
  }
  ctx_.log().info("ROS 2 topics under {} (frames {}, {}, {}, {})", Ros2TopicName(options_.ros_namespace, ""),
                  options_.map_frame, options_.odom_frame, options_.base_frame, options_.scan_frame);
}

void Ros2BridgeNode::PublishStatic() {
  tf2_msgs::msg::TFMessage tf;
  tf.transforms().push_back(
      ToRosTransform(ctx_.Now(), options_.base_frame, options_.scan_frame,
                     {options_.depth_mount[0], options_.depth_mount[1], options_.depth_mount[2]}));
  tf_static_pub_->Write(tf);
}

Ros2BridgeNode::~Ros2BridgeNode() {
  ctx_.log().info("{} maps, {} scans, {} odometry transforms, {} trajectories, {} goals, {} clock ticks bridged", maps_,
                  scans_, tfs_, paths_, goals_, clocks_);
}

}  // namespace ralc::ros2_bridge
