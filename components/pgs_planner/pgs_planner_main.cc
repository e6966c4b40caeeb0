// ralc_pgs_planner: the pose-graph-stabilizing hull tours (components/pgs_planner).
#include "components/common/runtime/component.h"
#include "components/pgs_planner/node/pgs_node.h"

int main(int argc, char** argv) {
  using ralc::pgs_planner::PgsNodeOptions;
  return ralc::runtime::RunComponent<PgsNodeOptions>(
      argc, argv, {"pgs_planner", "Pose graph stabilizing: hull tours of a region or the whole graph"},
      [](ralc::runtime::NodeContext& ctx, const PgsNodeOptions& o) {
        return std::make_unique<ralc::pgs_planner::PgsNode>(ctx, o);
      });
}
