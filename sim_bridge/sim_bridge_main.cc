// ralc_sim_bridge: the simulated robot and world (Box2D), its sensors, the sim clock and lockstep.
#include "components/common/runtime/component.h"
#include "sim_bridge/core/bridge_options.h"
#include "sim_bridge/core/floor_plan.h"
#include "sim_bridge/node/sim_node.h"

int main(int argc, char** argv) {
  using ralc::sim::BridgeOptions;
  return ralc::runtime::RunComponent<BridgeOptions>(
      argc, argv, {"sim_bridge", "Simulated robot, world and sensors (Box2D), sim clock and lockstep"},
      [](ralc::runtime::NodeContext& ctx, const BridgeOptions& o) {
        return std::make_unique<ralc::sim::SimBridgeNode>(ctx, o,
                                                          ralc::sim::LoadPlan(o.plan, ralc::sim::DefaultPlansDir()));
      });
}
