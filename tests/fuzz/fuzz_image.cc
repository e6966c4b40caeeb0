// The floor plans' image decoders (sim_bridge/core/floor_plan.h): the same bytes as a PGM and as a PNG.
// Accepted errors: InputError. A decoded image has exactly width x height pixels.

#include <cstddef>
#include <cstdint>
#include <string>

#include "components/common/core/errors.h"
#include "sim_bridge/core/floor_plan.h"
#include "tests/fuzz/fuzz_support.h"

namespace {

void Check(const ralc::sim::GreyImage& img) {
  if (img.width <= 0 || img.height <= 0) __builtin_trap();
  if (img.pixels.size() != static_cast<std::size_t>(img.width) * img.height) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes = ralc::fuzz::AsString(data, size);
  try {
    Check(ralc::sim::DecodePgm(bytes, "fuzz.pgm"));
  } catch (const ralc::common::InputError&) {
  }
  try {
    Check(ralc::sim::DecodePng(bytes, "fuzz.png"));
  } catch (const ralc::common::InputError&) {
  }
  return 0;
}
