// ralc_sensing: per-keyframe local occupancy submaps from depth scans.
#include "components/common/runtime/component.h"
#include "components/sensing/node/sensing_node.h"

int main(int argc, char** argv) {
  using ralc::sensing::SensingNodeOptions;
  return ralc::runtime::RunComponent<SensingNodeOptions>(
      argc, argv, {"sensing", "Local occupancy submaps (OctoMap, 5 cm) per keyframe from depth scans"},
      [](ralc::runtime::NodeContext& ctx, const SensingNodeOptions& o) {
        return std::make_unique<ralc::sensing::SensingNode>(ctx, o);
      });
}
