// ralc_mapper: the global occupancy map from submaps at the optimized keyframe poses.
#include "components/common/runtime/component.h"
#include "components/mapper/node/mapper_node.h"

int main(int argc, char** argv) {
  using ralc::mapper::MapperNodeOptions;
  return ralc::runtime::RunComponent<MapperNodeOptions>(
      argc, argv, {"mapper", "Global occupancy map: submaps fused at the pose graph's keyframe poses"},
      [](ralc::runtime::NodeContext& ctx, const MapperNodeOptions& o) {
        return std::make_unique<ralc::mapper::MapperNode>(ctx, o);
      });
}
