// ralc_explorer: the exploration flow chart, one planning cycle per second of sim time.
#include "components/common/runtime/component.h"
#include "components/explorer/node/explorer_node.h"

int main(int argc, char** argv) {
  using ralc::explorer::ExplorerNodeOptions;
  return ralc::runtime::RunComponent<ExplorerNodeOptions>(
      argc, argv, {"explorer", "The exploration flow chart: goals from the planners to the navigator"},
      [](ralc::runtime::NodeContext& ctx, const ExplorerNodeOptions& o) {
        return std::make_unique<ralc::explorer::ExplorerNode>(ctx, o);
      });
}
