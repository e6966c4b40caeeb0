// ROS map_server floor plans (sim_bridge/core/floor_plan.h): the input is the YAML's text, then a NUL
// byte, then the image's bytes (read as whatever file the YAML names: PGM, or PNG by its extension).
// Accepted errors: InputError. A plan that loads is converted as the simulator and the evaluation do.

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "components/common/core/errors.h"
#include "sim_bridge/core/floor_plan.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input = ralc::fuzz::AsString(data, size);
  const std::size_t split = input.find('\0');
  const std::string yaml_text = input.substr(0, split);
  const std::string image = split == std::string::npos ? std::string() : input.substr(split + 1);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception&) {
    return 0;  // not YAML: the file loader turns this into an InputError (config_test covers it)
  }
  try {
    const auto plan = ralc::sim::MapServerFromYaml(root, "fuzz.yaml", [&](const std::string& path) {
      if (path.size() >= 4 && path.compare(path.size() - 4, 4, ".png") == 0) {
        return ralc::sim::DecodePng(image, path);
      }
      return ralc::sim::DecodePgm(image, path);
    });
    const auto grid = ralc::sim::ToOccupancyGrid(plan);
    if (grid.data.size() != static_cast<std::size_t>(plan.width) * plan.height) __builtin_trap();
  } catch (const ralc::common::InputError&) {
  }
  return 0;
}
