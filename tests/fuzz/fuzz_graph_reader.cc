// g2o and TORO pose-graph files (components/pose_graph/core/io.h). Accepted errors: InputError. What the
// reader accepts, the writer writes in the same format and the reader reads back with the same nodes and
// factors.

#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "components/common/core/errors.h"
#include "components/pose_graph/core/io.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(ralc::fuzz::AsString(data, size));
  ralc::pose_graph::LoadedGraph g;
  try {
    g = ralc::pose_graph::ReadGraph(in, "fuzz.g2o");
  } catch (const ralc::common::InputError&) {
    return 0;
  }
  std::ostringstream out;
  ralc::pose_graph::WriteGraph(g.graph, out, g.format);
  std::istringstream again(out.str());
  const auto back = ralc::pose_graph::ReadGraph(again, "fuzz-rewritten.g2o");
  if (back.graph.num_nodes() != g.graph.num_nodes() || back.graph.num_factors() != g.graph.num_factors()) {
    __builtin_trap();
  }
  return 0;
}
