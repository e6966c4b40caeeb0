// ralc_alc_planner: active loop closure targets for the explorer (components/alc_planner).
#include "components/alc_planner/node/alc_node.h"
#include "components/common/runtime/component.h"

int main(int argc, char** argv) {
  using ralc::alc_planner::AlcNodeOptions;
  return ralc::runtime::RunComponent<AlcNodeOptions>(
      argc, argv, {"alc_planner", "Active loop closure: ALC candidates, Delta U and the target"},
      [](ralc::runtime::NodeContext& ctx, const AlcNodeOptions& o) {
        return std::make_unique<ralc::alc_planner::AlcNode>(ctx, o);
      });
}
