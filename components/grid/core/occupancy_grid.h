#pragma once

// The occupancy grid every core shares (sensing's submaps, the mapper's global map, the planners, the
// evaluation): the same cells as ralc_msgs::OccupancyGrid and ROS's nav_msgs/OccupancyGrid.

#include <cmath>
#include <cstdint>
#include <vector>

namespace ralc::grid {

// The cell sizes a grid may have wherever one comes in (DDS message checks, checkpoints, the mapper):
// 0.1 mm to 100 m. The mapper resamples a submap by its cell size, so a finite but absurd one (1e-192 m,
// found by fuzz_checkpoint_state) would turn a submap index into a number no integer holds.
inline constexpr double kMinResolutionM = 1e-4;
inline constexpr double kMaxResolutionM = 100.0;
inline bool ValidResolution(double m) { return m >= kMinResolutionM && m <= kMaxResolutionM; }  // false for NaN

struct OccupancyGrid {
  double resolution_m = 0.05;
  int width = 0, height = 0;
  double origin_x = 0, origin_y = 0;  // lower-left corner of cell (0, 0), in the grid's frame
  std::vector<std::int8_t> data;      // row-major from the lowest y: -1 unknown, 0..100 occupancy percent

  std::int8_t at(int col, int row) const { return data[static_cast<std::size_t>(row) * width + col]; }
  bool InBounds(int col, int row) const { return col >= 0 && row >= 0 && col < width && row < height; }
  int Index(int col, int row) const { return row * width + col; }
  // The cell containing a point (may be out of bounds) and a cell's centre.
  int Col(double x) const { return static_cast<int>(std::floor((x - origin_x) / resolution_m)); }
  int Row(double y) const { return static_cast<int>(std::floor((y - origin_y) / resolution_m)); }
  double CellX(int col) const { return origin_x + (col + 0.5) * resolution_m; }
  double CellY(int row) const { return origin_y + (row + 0.5) * resolution_m; }
};

}  // namespace ralc::grid
