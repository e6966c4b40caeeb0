#pragma once

// Small plans built in code for the simulator's tests.

#include "sim_bridge/core/floor_plan.h"

namespace ralc::sim::testing {

// A rectangular room: free interior [0, w_m] x [0, h_m] in the map frame, surrounded by a solid border
// `wall_cells` thick.
inline FloorPlan MakeRoom(double w_m, double h_m, double res = 0.05, int wall_cells = 2) {
  FloorPlan p;
  p.name = "room";
  p.source = "test";
  p.resolution_m = res;
  const int iw = static_cast<int>(std::lround(w_m / res)), ih = static_cast<int>(std::lround(h_m / res));
  p.width = iw + 2 * wall_cells;
  p.height = ih + 2 * wall_cells;
  p.origin_x = -wall_cells * res;
  p.origin_y = -wall_cells * res;
  p.cells.assign(static_cast<std::size_t>(p.width) * p.height, Cell::kOccupied);
  for (int r = wall_cells; r < wall_cells + ih; ++r) {
    for (int c = wall_cells; c < wall_cells + iw; ++c) p.cells[static_cast<std::size_t>(r) * p.width + c] = Cell::kFree;
  }
  return p;
}

}  // namespace ralc::sim::testing
