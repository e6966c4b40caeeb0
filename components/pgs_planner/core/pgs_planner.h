#pragma once

// The PGS (pose graph stabilizing) planner of the paper's region refinement and global stabilization:
// the convex hull of the keyframe positions (of a region, or of the whole graph at the end) by
// QuickHull, and a tour of its vertices from the one nearest the robot, clockwise round to it, then
// counter-clockwise round to it again: each vertex passed twice, facing opposite ways, which is what a
// forward-looking camera needs to close loops between the hull's sides. Pure C++ (no DDS).
//
// Our choices where the paper is silent (docs/exploration.md): hull vertices closer than
// min_vertex_spacing_m to the previous kept one are merged (a waypoint a few centimetres from the last is
// no stabilization); each waypoint faces along the tour (towards the next one); a vertex the navigator
// cannot reach is skipped with its reason and the tour goes on; at most max_vertices are kept (the
// smallest-area ones dropped first); fewer than three distinct vertices (all
// keyframes on a line) make a tour of what there is.

#include <optional>
#include <string>
#include <vector>

#include "components/pgs_planner/core/quickhull.h"

namespace ralc::pgs_planner {

struct PgsOptions {
  double min_vertex_spacing_m = 0.5;  // hull vertices closer than this to the previous kept one are merged
  // At most this many vertices (0: no limit): the least significant ones (smallest triangle with their
  // neighbours) go first. A tour passes each vertex twice, so its length grows with them; the home's
  // whole-graph hull has a dozen vertices a metre or two apart, few of which change its shape.
  int max_vertices = 0;
  // true: clockwise round to the start, then counter-clockwise round to it again (2n+1 waypoints, every
  // hull edge driven both ways). false: clockwise through every vertex, then counter-clockwise back the
  // same way (2n-1 waypoints): every vertex still passed facing both ways, the edge closing the loop not
  // driven (a quarter less travel on a square). Measured in docs/exploration.md.
  bool closed_loops = true;
};

struct Waypoint {
  std::size_t index = 0;  // in the tour
  Point position;
  double yaw = 0;  // facing the next waypoint (the last: as the one before)
};

struct Skipped {
  std::size_t index = 0;
  Point position;
  std::string reason;
};

class PgsPlanner {
 public:
  explicit PgsPlanner(const PgsOptions& options = PgsOptions{}) : options_(options) {}

  // Starts a tour over the hull of `keyframes` from the vertex nearest `robot` (replaces any tour).
  // No keyframes: done at once.
  void Start(const std::vector<Point>& keyframes, const Point& robot);

  // The current waypoint; none when the tour is done.
  std::optional<Waypoint> Current() const;
  // The current waypoint was reached, or cannot be: on to the next.
  void Reached();
  void Unreachable(const std::string& reason);

  bool done() const { return next_ >= tour_.size(); }
  const std::vector<Point>& hull() const { return hull_; }  // counter-clockwise, after merging
  const std::vector<Point>& tour() const { return tour_; }
  const std::vector<Skipped>& skipped() const { return skipped_; }
  std::size_t reached() const { return reached_; }

 private:
  PgsOptions options_;
  std::vector<Point> hull_;
  std::vector<Point> tour_;
  std::size_t next_ = 0;
  std::size_t reached_ = 0;
  std::vector<Skipped> skipped_;
};

}  // namespace ralc::pgs_planner
