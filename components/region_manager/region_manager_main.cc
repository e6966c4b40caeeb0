// ralc_region_manager: the regions of an R-ALC exploration (components/region_manager).
#include "components/common/runtime/component.h"
#include "components/region_manager/node/region_manager_node.h"

int main(int argc, char** argv) {
  using ralc::region_manager::RegionManagerNodeOptions;
  return ralc::runtime::RunComponent<RegionManagerNodeOptions>(
      argc, argv, {"region_manager", "Regions, their phases and marginalization on completion (R-ALC)"},
      [](ralc::runtime::NodeContext& ctx, const RegionManagerNodeOptions& o) {
        return std::make_unique<ralc::region_manager::RegionManagerNode>(ctx, o);
      });
}
