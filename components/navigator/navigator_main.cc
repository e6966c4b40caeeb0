// ralc_navigator: goals to velocity commands on the inflated global map.
#include "components/common/runtime/component.h"
#include "components/navigator/node/navigator_node.h"

int main(int argc, char** argv) {
  using ralc::navigator::NavigatorNodeOptions;
  return ralc::runtime::RunComponent<NavigatorNodeOptions>(
      argc, argv, {"navigator", "A* on the inflated map, pure pursuit, reactive stop, recovery"},
      [](ralc::runtime::NodeContext& ctx, const NavigatorNodeOptions& o) {
        return std::make_unique<ralc::navigator::NavigatorNode>(ctx, o);
      });
}
