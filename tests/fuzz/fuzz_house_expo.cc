// HouseExpo JSON floor plans (sim_bridge/core/floor_plan.h). Accepted errors: InputError. Rasterized at
// 0.25 m rather than the default 0.05 m so that each input costs 25 times fewer cells; the code path is
// the same.

#include <cstddef>
#include <cstdint>
#include <string>

#include "components/common/core/errors.h"
#include "sim_bridge/core/floor_plan.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const auto plan = ralc::sim::ParseHouseExpo(ralc::fuzz::AsString(data, size), "fuzz.json", 0.25);
    if (plan.cells.size() != static_cast<std::size_t>(plan.width) * plan.height) __builtin_trap();
    if (plan.CountCells(ralc::sim::Cell::kFree) == 0) __builtin_trap();  // ValidatePlan promises one
  } catch (const ralc::common::InputError&) {
  }
  return 0;
}
