// ralc_sim_probe: drives the simulated robot with a scripted command and records what comes back.
#include "components/common/runtime/component.h"
#include "sim_bridge/probe/sim_probe.h"

int main(int argc, char** argv) {
  using ralc::sim::ProbeOptions;
  return ralc::runtime::RunComponent<ProbeOptions>(
      argc, argv, {"sim_probe", "Drives the simulated robot with a scripted command and records the ground truth"},
      [](ralc::runtime::NodeContext& ctx, const ProbeOptions& o) {
        return std::make_unique<ralc::sim::SimProbeNode>(ctx, o);
      });
}
