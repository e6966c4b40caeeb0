#pragma once

// An occupancy grid into checkpoint.proto's Grid (cells deflated with zlib) and back.

#include "components/checkpointer/proto/checkpoint.pb.h"
#include "components/grid/core/occupancy_grid.h"

namespace ralc::checkpointer {

void PutGrid(const grid::OccupancyGrid& g, checkpoint::Grid* out);
// std::invalid_argument when the grid is malformed (sizes, damaged cells).
grid::OccupancyGrid GetGrid(const checkpoint::Grid& in);

}  // namespace ralc::checkpointer
