// ralc_pose_graph: keyframes into the pose graph, loop closures, optimization, covariances, marginalization.
#include "components/common/runtime/component.h"
#include "components/pose_graph/node/pose_graph_node.h"

int main(int argc, char** argv) {
  using ralc::pose_graph::PoseGraphNodeOptions;
  return ralc::runtime::RunComponent<PoseGraphNodeOptions>(
      argc, argv, {"pose_graph", "Pose graph: loop closures and optimization over vio's keyframes"},
      [](ralc::runtime::NodeContext& ctx, const PoseGraphNodeOptions& o) {
        return std::make_unique<ralc::pose_graph::PoseGraphNode>(ctx, o);
      });
}
