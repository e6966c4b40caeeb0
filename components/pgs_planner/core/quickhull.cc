#include "components/pgs_planner/core/quickhull.h"

#include <algorithm>
#include <cmath>

namespace ralc::pgs_planner {

namespace {

// Twice the signed area of (a, b, c): > 0 when c lies left of a -> b.
double Cross(const Point& a, const Point& b, const Point& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// Appends the hull vertices strictly between a and b (exclusive) on the right of a -> b, in order from a
// to b. `side` holds the points right of a -> b.
void Recurse(const Point& a, const Point& b, const std::vector<Point>& side, double eps, std::vector<Point>* out) {
  if (side.empty()) return;
  // The farthest from the line: a hull vertex. Among equally far ones (on a line parallel to a -> b)
  // the one farthest towards b, an end of that line: a middle one is no vertex.
  std::size_t far = 0;
  double best = -1, along = 0;
  for (std::size_t i = 0; i < side.size(); ++i) {
    const double d = -Cross(a, b, side[i]);
    const double t = (side[i].x - a.x) * (b.x - a.x) + (side[i].y - a.y) * (b.y - a.y);
    if (d > best + eps || (d >= best - eps && t > along)) {
      best = std::max(best, d);
      along = t;
      far = i;
    }
  }
  const Point c = side[far];
  std::vector<Point> right_ac, right_cb;
  for (const Point& p : side) {
    if (-Cross(a, c, p) > eps)
      right_ac.push_back(p);
    else if (-Cross(c, b, p) > eps)
      right_cb.push_back(p);
  }
  Recurse(a, c, right_ac, eps, out);
  out->push_back(c);
  Recurse(c, b, right_cb, eps, out);
}

}  // namespace

std::vector<Point> QuickHull(const std::vector<Point>& points) {
  if (points.empty()) return {};
  auto less = [](const Point& p, const Point& q) { return p.x < q.x || (p.x == q.x && p.y < q.y); };
  const Point lo = *std::min_element(points.begin(), points.end(), less);
  const Point hi = *std::max_element(points.begin(), points.end(), less);
  if (lo.x == hi.x && lo.y == hi.y) return {lo};
  // A tolerance relative to the set's extent: points within it of a line count as on it.
  const double extent = std::hypot(hi.x - lo.x, hi.y - lo.y);
  double span = extent;
  for (const Point& p : points) span = std::max(span, std::max(std::abs(p.x - lo.x), std::abs(p.y - lo.y)));
  const double eps = 1e-12 * span * span;
  std::vector<Point> below, above;  // right of lo -> hi, right of hi -> lo
  for (const Point& p : points) {
    const double c = Cross(lo, hi, p);
    if (c < -eps)
      below.push_back(p);
    else if (c > eps)
      above.push_back(p);
  }
  // Counter-clockwise from lo: along the lower chain (right of lo -> hi) to hi, then the upper one back.
  std::vector<Point> hull{lo};
  Recurse(lo, hi, below, eps, &hull);
  hull.push_back(hi);
  Recurse(hi, lo, above, eps, &hull);
  return hull;
}

}  // namespace ralc::pgs_planner
