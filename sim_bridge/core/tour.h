#pragma once

// A scripted driver that tours a plan (for tests, benchmarks and sim_probe): from target to target along a
// breadth-first path through cells with min_clearance_m of clearance, steering on the pose it is given
// (ground truth in tests). The targets are either random reachable free cells 3 m or more away
// (deterministic in the seed) or a route: the given points in order, over and over (a scripted loop).

#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "sim_bridge/core/floor_plan.h"
#include "sim_bridge/core/world.h"

namespace ralc::sim {

class Tour {
 public:
  Tour(const FloorPlan& plan, const Pose2& start, std::uint64_t seed, double min_clearance_m = 0.35);
  // A route of (x, y) points in the plan's frame, visited in order and then again from the first. Throws
  // common::InputError naming the point when one is not reachable from `start` with the clearance (a point
  // within 0.5 m of a reachable cell snaps to it).
  Tour(const FloorPlan& plan, const Pose2& start, std::vector<std::pair<double, double>> route,
       double min_clearance_m = 0.35);

  // (v, w) towards the next waypoint from `pose`.
  std::pair<double, double> Command(const Pose2& pose);

  std::size_t targets_reached() const { return targets_; }
  // Route mode: completed passes through the whole route.
  std::size_t laps() const { return route_.empty() ? 0 : targets_ / route_.size(); }

 private:
  int Cell(double x, double y) const;
  std::pair<std::vector<int>, std::vector<int>> Bfs(int from, int to) const;
  void Plan(const Pose2& pose);
  bool PathTo(int from, int to);

  const FloorPlan& plan_;
  std::mt19937_64 rng_;
  std::vector<bool> ok_;
  std::vector<int> reach_;
  std::vector<int> route_;  // target cells of a route
  std::vector<std::pair<double, double>> path_;
  std::size_t next_ = 0;
  std::size_t targets_ = 0;
};

}  // namespace ralc::sim
