#pragma once

// The convex hull of points in the plane by QuickHull (Barber, Dobkin, Huhdanpaa 1996, in 2D): the
// extreme points in x split the set; each side recurses on the point farthest from the dividing line,
// dropping what lies inside the triangle. Expected O(n log n).

#include <vector>

namespace ralc::pgs_planner {

struct Point {
  double x = 0;
  double y = 0;
};

// The hull's vertices counter-clockwise, starting from the lowest-x (then lowest-y) point; points on an
// edge between two vertices (collinear) and repeated points are not vertices. One point for a set of
// identical points, two for collinear sets, none for an empty set.
std::vector<Point> QuickHull(const std::vector<Point>& points);

}  // namespace ralc::pgs_planner
