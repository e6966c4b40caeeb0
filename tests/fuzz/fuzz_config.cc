// YAML configuration (components/common/core/config.h): the input is one YAML document, loaded as a
// launch stack (components/launch/core/stack.h, from a file as `ralc launch` reads it) and into every
// core option schema, at the root and at each map inside it (deploy/config/*.yaml nest a component's
// options one or two levels down). Accepted errors: InputError; a config either loads with every check
// passed or names its file and key.

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "components/common/core/config.h"
#include "components/common/core/errors.h"
#include "components/explorer/core/explorer.h"
#include "components/frontier_planner/core/frontier_planner.h"
#include "components/grid/core/costmap.h"
#include "components/launch/core/stack.h"
#include "components/mapper/core/global_map.h"
#include "components/navigator/core/navigator.h"
#include "components/pose_graph/backend/backend.h"
#include "components/region_manager/core/checkpoint_requests.h"
#include "components/region_manager/core/region_manager.h"
#include "components/sensing/core/submap_builder.h"
#include "components/vio/core/estimator.h"
#include "sim_bridge/core/bridge_options.h"
#include "sim_bridge/core/simulator.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

template <class T>
void TryLoad(const YAML::Node& node) {
  try {
    (void)T::Schema().Load(node, "fuzz.yaml");
  } catch (const ralc::common::InputError&) {
  }
}

void LoadEverySchema(const YAML::Node& node, int depth) {
  using namespace ralc;
  TryLoad<explorer::ExplorerOptions>(node);
  TryLoad<frontier::FrontierOptions>(node);
  TryLoad<grid::CostmapOptions>(node);
  TryLoad<mapper::MapperOptions>(node);
  TryLoad<navigator::NavigatorOptions>(node);
  TryLoad<pose_graph::BackendOptions>(node);
  TryLoad<region_manager::RegionManagerOptions>(node);
  TryLoad<region_manager::CheckpointRequestOptions>(node);
  TryLoad<sensing::SensingOptions>(node);
  TryLoad<vio::VioOptions>(node);
  TryLoad<sim::BridgeOptions>(node);
  TryLoad<sim::SimOptions>(node);
  TryLoad<launch::StackSpec>(node);
  if (depth == 0 || !node.IsMap()) return;
  for (const auto& kv : node) {
    if (kv.second.IsMap()) LoadEverySchema(kv.second, depth - 1);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = ralc::fuzz::AsString(data, size);
  try {
    (void)ralc::launch::LoadStack(ralc::fuzz::WriteScratch("stack.yaml", text));
  } catch (const ralc::common::InputError&) {
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return 0;  // LoadYamlFile (above) turned the same into an InputError
  }
  LoadEverySchema(root, 2);
  return 0;
}
