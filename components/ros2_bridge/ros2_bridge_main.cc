// ralc_ros2_bridge: ralc's map, pose, scan, trajectory and goal as ROS 2 standard messages
// (components/ros2_bridge, docs/ros2.md).
#include "components/common/runtime/component.h"
#include "components/ros2_bridge/node/ros2_bridge_node.h"

int main(int argc, char** argv) {
  using ralc::ros2_bridge::Ros2BridgeOptions;
  return ralc::runtime::RunComponent<Ros2BridgeOptions>(
      argc, argv, {"ros2_bridge", "ralc's map, pose, scan and trajectory as ROS 2 messages (rt/ topics)"},
      [](ralc::runtime::NodeContext& ctx, const Ros2BridgeOptions& o) {
        return std::make_unique<ralc::ros2_bridge::Ros2BridgeNode>(ctx, o);
      });
}
