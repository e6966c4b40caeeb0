#pragma once

// Solid cells merged into few axis-aligned rectangles, so the physics world holds one fixture per
// rectangle rather than one per cell.

#include <vector>

#include "sim_bridge/core/floor_plan.h"

namespace ralc::sim {

// A rectangle of cells [col0, col1) x [row0, row1).
struct CellRect {
  int col0, row0, col1, row1;
  int cells() const { return (col1 - col0) * (row1 - row0); }
};

// Covers every solid cell of the plan exactly once. Greedy: each row is cut into maximal runs of solid
// cells, and a run identical to the one right below it extends that rectangle upwards. O(cells).
std::vector<CellRect> MergeSolidCells(const FloorPlan& plan);

}  // namespace ralc::sim
