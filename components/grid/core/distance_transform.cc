#include "components/grid/core/distance_transform.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ralc::grid {

namespace {

// 1D squared distance transform of f (Felzenszwalb & Huttenlocher, "Distance transforms of sampled
// functions", 2012): the lower envelope of the parabolas (q - p)^2 + f(p). "Infinite" is 1e20.
void Dt1d(const std::vector<double>& f, std::vector<double>& d, std::vector<int>& v, std::vector<double>& z) {
  const int n = static_cast<int>(f.size());
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  for (int q = 1; q < n; ++q) {
    double s = ((f[q] + 1.0 * q * q) - (f[v[k]] + 1.0 * v[k] * v[k])) / (2.0 * q - 2.0 * v[k]);
    while (s <= z[k]) {
      --k;
      s = ((f[q] + 1.0 * q * q) - (f[v[k]] + 1.0 * v[k] * v[k])) / (2.0 * q - 2.0 * v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    d[q] = 1.0 * (q - v[k]) * (q - v[k]) + f[v[k]];
  }
}

}  // namespace

std::vector<double> DistanceTransform(const std::vector<bool>& mask, int width, int height, double none) {
  std::vector<double> g;
  DistanceTransform(mask, width, height, none, &g);
  return g;
}

void DistanceTransform(const std::vector<bool>& mask, int width, int height, double none, std::vector<double>* out) {
  const double inf = 1e20;
  std::vector<double>& g = *out;
  g.resize(mask.size());
  for (std::size_t k = 0; k < mask.size(); ++k) g[k] = mask[k] ? 0.0 : inf;
  const int n = std::max(width, height);
  std::vector<double> f(n), d(n), z(n + 1);
  std::vector<int> v(n);
  // Columns, then rows.
  for (int col = 0; col < width; ++col) {
    f.resize(height), d.resize(height);
    for (int row = 0; row < height; ++row) f[row] = g[static_cast<std::size_t>(row) * width + col];
    Dt1d(f, d, v, z);
    for (int row = 0; row < height; ++row) g[static_cast<std::size_t>(row) * width + col] = d[row];
  }
  for (int row = 0; row < height; ++row) {
    f.resize(width), d.resize(width);
    for (int col = 0; col < width; ++col) f[col] = g[static_cast<std::size_t>(row) * width + col];
    Dt1d(f, d, v, z);
    for (int col = 0; col < width; ++col) g[static_cast<std::size_t>(row) * width + col] = d[col];
  }
  for (double& x : g) x = x >= inf / 2 ? none : std::sqrt(x);
}

}  // namespace ralc::grid
