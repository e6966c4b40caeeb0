// ralc_vio: visual-inertial-wheel odometry and keyframes from the robot's sensors.
#include "components/common/runtime/component.h"
#include "components/vio/node/vio_node.h"

int main(int argc, char** argv) {
  using ralc::vio::VioNodeOptions;
  return ralc::runtime::RunComponent<VioNodeOptions>(
      argc, argv, {"vio", "Visual-inertial-wheel odometry: slam/odometry and slam/keyframe from the sensors"},
      [](ralc::runtime::NodeContext& ctx, const VioNodeOptions& o) {
        return std::make_unique<ralc::vio::VioNode>(ctx, o);
      });
}
