#pragma once

// Exact Euclidean distance transform (Felzenszwalb & Huttenlocher) on a width x height grid, row-major.

#include <vector>

namespace ralc::grid {

// Distance in cells from every cell to the nearest cell where `mask` is true; `none` where no cell is.
std::vector<double> DistanceTransform(const std::vector<bool>& mask, int width, int height, double none);

}  // namespace ralc::grid
