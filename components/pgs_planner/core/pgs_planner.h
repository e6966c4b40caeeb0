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
  // SLAM-aware return lap (our extension, off by default: the paper drives both laps in full). After the
  // first (clockwise) lap, the return lap visits only the vertices near which that lap closed no loop
  // (LoopClosed within closure_radius_m); where every vertex got one, the tour ends with the first lap.
  // Measured in docs/results.md.
  bool slam_aware_return = false;
  double closure_radius_m = 1.0;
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
  // A loop closure was accepted for a keyframe made during this tour, at `where` (map frame). Marks the
  // hull vertices within closure_radius_m as closed (slam_aware_return uses it; harmless otherwise).
  void LoopClosed(const Point& where);

  bool done() const { return next_ >= tour_.size(); }
  const std::vector<Point>& hull() const { return hull_; }  // counter-clockwise, after merging
  const std::vector<Point>& tour() const { return tour_; }
  const std::vector<Skipped>& skipped() const { return skipped_; }
  std::size_t reached() const { return reached_; }
  // Return-lap waypoints left out because the first lap closed a loop there (slam_aware_return).
  std::size_t return_skipped() const { return return_skipped_; }

 private:
  void TrimReturnLap();

  PgsOptions options_;
  std::vector<Point> hull_;
  std::vector<Point> tour_;
  std::vector<std::size_t> tour_vertex_;  // the hull vertex of each waypoint
  std::vector<bool> closed_;              // per hull vertex: a loop closed near it during the tour
  std::size_t return_from_ = 0;           // the first waypoint of the return lap (tour_.size(): none)
  std::size_t return_skipped_ = 0;
  std::size_t next_ = 0;
  std::size_t reached_ = 0;
  std::vector<Skipped> skipped_;
};

}  // namespace ralc::pgs_planner
