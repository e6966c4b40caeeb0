#include "components/region_manager/core/region.h"

#include <algorithm>
#include <stdexcept>

namespace ralc::region_manager {

void Validate(const RegionSize& s) {
  if (!(s.w_min > 0 && s.h_min > 0 && s.w_min <= s.w_max && s.h_min <= s.h_max && s.radius > 0)) {
    throw std::invalid_argument("region sizes: need 0 < w_min <= w_max, 0 < h_min <= h_max and radius > 0");
  }
}

Rect InitialRect(const Point& robot, const RegionSize& s) {
  return Rect{robot.x - 0.5 * s.w_min, robot.y - 0.5 * s.h_min, robot.x + 0.5 * s.w_min, robot.y + 0.5 * s.h_min};
}

namespace {

// One axis: [a, b] joined with [c - r, c + r], at most `max` long, containing [a, b], centred on c as
// far as that allows. [a, b] is at most `max` long.
std::pair<double, double> GrowAxis(double a, double b, double c, double r, double max) {
  const double lo = std::min(a, c - r), hi = std::max(b, c + r);
  const double length = std::min(hi - lo, std::max(max, b - a));
  // The start s: s <= a and s + length >= b (contains the old), s >= lo and s + length <= hi (no more
  // than asked for).
  const double s_min = std::max(b - length, lo), s_max = std::min(a, hi - length);
  const double s = std::clamp(c - 0.5 * length, s_min, std::max(s_min, s_max));
  return {s, s + length};
}

}  // namespace

Rect Grow(const Rect& rect, const Point& robot, const RegionSize& size) {
  const auto [x0, x1] = GrowAxis(rect.x_min, rect.x_max, robot.x, size.radius, size.w_max);
  const auto [y0, y1] = GrowAxis(rect.y_min, rect.y_max, robot.y, size.radius, size.h_max);
  return Rect{x0, y0, x1, y1};
}

}  // namespace ralc::region_manager
