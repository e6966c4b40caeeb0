#include "components/checkpointer/core/grid_codec.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "components/checkpointer/core/checkpoint_file.h"

namespace ralc::checkpointer {

void PutGrid(const grid::OccupancyGrid& g, checkpoint::Grid* out) {
  out->set_width(static_cast<std::uint32_t>(g.width));
  out->set_height(static_cast<std::uint32_t>(g.height));
  out->set_resolution(g.resolution_m);
  out->mutable_origin()->set_x(g.origin_x);
  out->mutable_origin()->set_y(g.origin_y);
  out->set_cells_zlib(Deflate(std::string(reinterpret_cast<const char*>(g.data.data()), g.data.size())));
}

grid::OccupancyGrid GetGrid(const checkpoint::Grid& in) {
  grid::OccupancyGrid g;
  if (in.width() > (1u << 16) || in.height() > (1u << 16)) {
    throw std::invalid_argument("grid of " + std::to_string(in.width()) + " x " + std::to_string(in.height()) +
                                " cells: too large");
  }
  // The mapper's bound on a render (GlobalMap::kMaxRenderCells, 0.25 km^2 at 5 cm): no grid it wrote is
  // larger (the global map; submaps are far smaller).
  constexpr std::uint64_t kMaxCells = 100'000'000;
  const std::uint64_t n = std::uint64_t{in.width()} * in.height();
  if (n > kMaxCells) {
    throw std::invalid_argument("grid of " + std::to_string(in.width()) + " x " + std::to_string(in.height()) +
                                " cells: more than " + std::to_string(kMaxCells));
  }
  if (n != 0 && !grid::ValidResolution(in.resolution())) {
    char text[96];
    std::snprintf(text, sizeof text, "grid resolution %.3g m: not within %g..%g m", in.resolution(),
                  grid::kMinResolutionM, grid::kMaxResolutionM);
    throw std::invalid_argument(text);
  }
  if (!std::isfinite(in.origin().x()) || !std::isfinite(in.origin().y())) {
    throw std::invalid_argument("grid origin not finite");
  }
  g.width = static_cast<int>(in.width());
  g.height = static_cast<int>(in.height());
  g.resolution_m = in.resolution();
  g.origin_x = in.origin().x();
  g.origin_y = in.origin().y();
  std::string cells;
  try {
    cells = n == 0 && in.cells_zlib().empty() ? std::string() : Inflate(in.cells_zlib(), n);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  g.data.assign(cells.begin(), cells.end());
  return g;
}

}  // namespace ralc::checkpointer
