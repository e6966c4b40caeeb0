// ralc_container: the processes of a stack as nodes of one process (the composed mode of `ralc explore
// --composed`). `ralc_container --config STACK.yaml` (or a stack process with `component: container`)
// reads the stack and gives each of its component processes a NodeHost of its own (participant, clock,
// strand, timers, heartbeat, lockstep client), configured from the process's config and args exactly as
// the separate process would be: the same node classes, in one address space (Fast DDS delivers between
// participants of one process without the network or shared memory). Its own heartbeat goes out under
// --name. A node asking to stop (the explorer done, the simulator at its time limit) stops them all.
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "components/alc_planner/node/alc_node.h"
#include "components/checkpointer/node/checkpointer_node.h"
#include "components/common/core/errors.h"
#include "components/common/runtime/component.h"
#include "components/explorer/node/explorer_node.h"
#include "components/frontier_planner/node/frontier_node.h"
#include "components/launch/core/stack.h"
#include "components/mapper/node/mapper_node.h"
#include "components/navigator/node/navigator_node.h"
#include "components/pgs_planner/node/pgs_node.h"
#include "components/pose_graph/node/pose_graph_node.h"
#include "components/region_manager/node/region_manager_node.h"
#include "components/sensing/node/sensing_node.h"
#include "components/vio/node/vio_node.h"
#include "sim_bridge/core/bridge_options.h"
#include "sim_bridge/core/floor_plan.h"
#include "sim_bridge/node/sim_node.h"

namespace {

using ralc::common::InputError;
using ralc::runtime::Node;
using ralc::runtime::NodeContext;
using ralc::runtime::RunnerFlags;

using Factory = std::function<std::unique_ptr<Node>(NodeContext&)>;
// Loads a component's options from its flags (config file and overrides; InputError when bad) and
// returns the factory of its node.
using Loader = std::function<Factory(const RunnerFlags&)>;

template <class Options, class Make>
Loader Entry(Make make) {
  return [make](const RunnerFlags& f) -> Factory {
    Options o = Options::Schema().LoadFileWithOverrides(f.config_path, f.overrides);
    if constexpr (ralc::runtime::detail::HasValidateInputs<Options>::value) Options::ValidateInputs(o);
    return [make, o](NodeContext& ctx) -> std::unique_ptr<Node> { return make(ctx, o); };
  };
}

// The entry of a node built from its context and options alone.
template <class NodeT, class Options>
Loader Plain() {
  return Entry<Options>(
      [](NodeContext& ctx, const Options& o) -> std::unique_ptr<Node> { return std::make_unique<NodeT>(ctx, o); });
}

const std::map<std::string, Loader>& Registry() {
  using namespace ralc;  // NOLINT
  static const std::map<std::string, Loader> registry = {
      {"sim_bridge", Entry<sim::BridgeOptions>([](NodeContext& ctx, const sim::BridgeOptions& o) {
         return std::make_unique<sim::SimBridgeNode>(ctx, o, sim::LoadPlan(o.plan, sim::DefaultPlansDir()));
       })},
      {"vio", Plain<vio::VioNode, vio::VioNodeOptions>()},
      {"sensing", Plain<sensing::SensingNode, sensing::SensingNodeOptions>()},
      {"pose_graph", Plain<pose_graph::PoseGraphNode, pose_graph::PoseGraphNodeOptions>()},
      {"mapper", Plain<mapper::MapperNode, mapper::MapperNodeOptions>()},
      {"frontier_planner", Plain<frontier::FrontierNode, frontier::FrontierNodeOptions>()},
      {"navigator", Plain<navigator::NavigatorNode, navigator::NavigatorNodeOptions>()},
      {"explorer", Plain<explorer::ExplorerNode, explorer::ExplorerNodeOptions>()},
      {"region_manager", Plain<region_manager::RegionManagerNode, region_manager::RegionManagerNodeOptions>()},
      {"alc_planner", Plain<alc_planner::AlcNode, alc_planner::AlcNodeOptions>()},
      {"pgs_planner", Plain<pgs_planner::PgsNode, pgs_planner::PgsNodeOptions>()},
      {"checkpointer", Plain<checkpointer::CheckpointerNode, checkpointer::CheckpointerNodeOptions>()},
  };
  return registry;
}

// The container's own heartbeat.
class ContainerNode : public Node {};

}  // namespace

int main(int argc, char** argv) {
  namespace runtime = ralc::runtime;
  runtime::ComponentRunner runner(
      {"container", "The processes of a stack (--config STACK.yaml) as nodes of one process"});
  if (const int rc = runner.ParseFlags(argc, argv); rc >= 0) return rc;
  const RunnerFlags& flags = runner.flags();
  if (flags.config_path.empty())
    return runner.BadInput("command line: key '--config': the stack to compose is required");

  // The container's own heartbeat (under --name) first, then the stack's processes in order.
  std::vector<runtime::ComponentRunner::HostedNode> hosted = {
      {flags, [](NodeContext&) { return std::make_unique<ContainerNode>(); }}};
  try {
    const ralc::launch::StackSpec stack = ralc::launch::LoadStack(flags.config_path);
    for (std::size_t i = 0; i < stack.processes.size(); ++i) {
      const auto& p = stack.processes[i];
      const std::string key = "processes[" + std::to_string(i) + "]";
      if (!p.is_component()) {
        throw InputError(stack.file, key, "'" + p.name + "' is a program, not a component: it cannot be composed");
      }
      const auto it = Registry().find(p.component);
      if (it == Registry().end()) {
        throw InputError(stack.file, key + ".component", "'" + p.component + "' cannot be composed");
      }
      std::vector<std::string> args = {"ralc_" + p.component,        "--name",      p.name,         "--domain",
                                       std::to_string(flags.domain), "--log-level", flags.log_level};
      if (!flags.profile.empty()) args.insert(args.end(), {"--profile", flags.profile});
      if (!flags.security_dir.empty()) args.insert(args.end(), {"--security", flags.security_dir});
      if (!p.config.empty()) args.insert(args.end(), {"--config", p.config});
      args.insert(args.end(), p.args.begin(), p.args.end());
      std::vector<char*> av;
      for (auto& a : args) av.push_back(a.data());
      runtime::ComponentRunner node_runner({p.component, ""});
      if (node_runner.ParseFlags(static_cast<int>(av.size()), av.data()) >= 0) {
        throw InputError(stack.file, key + ".args", "not accepted by " + p.component + " (above)");
      }
      hosted.push_back({node_runner.flags(), it->second(node_runner.flags())});
    }
  } catch (const InputError& e) {
    return runner.BadInput(e.what());
  }
  const std::size_t composed = hosted.size() - 1;
  if (flags.check_config) {
    std::cout << flags.config_path << ": ok (" << composed << " nodes)\n";
    return ralc::common::kExitOk;
  }

  return runner.RunHosts(hosted, [&](spdlog::logger& log) { log.info("{} nodes composed", composed); });
}
