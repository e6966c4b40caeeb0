// ralc_frontier_planner: frontier proposals for the explorer, one per planning cycle.
#include "components/common/runtime/component.h"
#include "components/frontier_planner/node/frontier_node.h"

int main(int argc, char** argv) {
  using ralc::frontier::FrontierNodeOptions;
  return ralc::runtime::RunComponent<FrontierNodeOptions>(
      argc, argv, {"frontier_planner", "Frontier detection (WFD) and ranking for the explorer"},
      [](ralc::runtime::NodeContext& ctx, const FrontierNodeOptions& o) {
        return std::make_unique<ralc::frontier::FrontierNode>(ctx, o);
      });
}
