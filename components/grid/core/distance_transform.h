#pragma once

// Exact Euclidean distance transform (Felzenszwalb & Huttenlocher) on a width x height grid, row-major.

#include <vector>

namespace ralc::grid {

// Distance in cells from every cell to the nearest cell where `mask` is true; `none` where no cell is.
std::vector<double> DistanceTransform(const std::vector<bool>& mask, int width, int height, double none);
// The same into `out` (resized to mask.size()), reusing its storage: no fresh allocation of a grid's worth of
// doubles per call when `out` is kept across calls.
void DistanceTransform(const std::vector<bool>& mask, int width, int height, double none, std::vector<double>* out);

}  // namespace ralc::grid
