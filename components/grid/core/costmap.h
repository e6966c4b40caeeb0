#pragma once

// Planning on an occupancy grid for a circular robot: the costmap (occupied cells inflated by the robot's
// radius plus a margin; a cost that decays away from obstacles so paths keep their distance), A* between
// two cells, a Dijkstra wavefront from one cell to all (the same path lengths as A*, for many goals at
// once), and line-of-sight path shortening. 8-connected; unknown cells are not traversable.

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "components/common/core/config.h"
#include "components/grid/core/occupancy_grid.h"

namespace ralc::grid {

struct CostmapOptions {
  double robot_radius_m = 0.17;
  double safety_margin_m = 0.08;  // lethal: closer than radius + margin to an occupied cell's centre
  double inflation_m = 0.4;       // beyond the lethal distance the cost decays to 0 over this distance
  double clearance_cost = 3.0;    // extra cost per metre travelled right at the lethal distance
  int occupied_percent = 65;      // a cell at or above this is an obstacle (map_server's 0.65)
  int free_percent = 20;          // a known cell below this is free (map_server's 0.196); between: neither

  static const common::config::Schema<CostmapOptions>& Schema();
};

class Costmap {
 public:
  Costmap() = default;  // empty (no cells) until Assign
  // std::invalid_argument when the grid's data does not have width * height cells.
  Costmap(const OccupancyGrid& grid, const CostmapOptions& options);
  // Rebuilds this costmap from `grid`: the same as constructing a new one, but in this one's storage. A
  // planner that keeps its costmap across cycles allocates (and page-faults) nothing per cycle when the
  // grid's size stays: ~11 MB a cycle on a 1,100 x 600 cell grid (55 x 30 m at 5 cm). Throws as the
  // constructor does (and leaves the costmap empty).
  void Assign(const OccupancyGrid& grid, const CostmapOptions& options);

  const OccupancyGrid& grid() const { return grid_; }
  const CostmapOptions& options() const { return options_; }
  int size() const { return grid_.width * grid_.height; }

  bool Free(int cell) const { return free_[cell]; }  // known free (not occupied, not unknown)
  bool Unknown(int cell) const { return grid_.data[cell] < 0; }
  bool Occupied(int cell) const { return grid_.data[cell] >= options_.occupied_percent; }
  // Occupied, or neither free nor occupied next to an occupied cell (an obstacle's fringe); unknown cells
  // are not obstacles. Clearance and inflation count from these.
  bool Obstacle(int cell) const { return obstacle_[cell]; }
  // Free and far enough from every occupied cell for the robot's disc with the margin.
  bool Traversable(int cell) const { return traversable_[cell] != 0; }
  // Metres from the cell's centre to the nearest Obstacle cell's centre (large when none). The obstacle
  // cell's edge is up to half a cell (a corner 0.7 cell) nearer: the safety margin counts from centres.
  double Clearance(int cell) const { return clearance_[cell]; }
  // Multiplier of the distance travelled through the cell (1 far from obstacles).
  double StepCost(int cell) const { return step_cost_[cell]; }

  // The cell of a point, or -1 outside the grid.
  int CellAt(double x, double y) const;
  std::pair<double, double> Centre(int cell) const;
  // The traversable cell nearest to `cell` within `radius_m` (itself when traversable), or -1.
  int NearestTraversable(int cell, double radius_m) const;
  // The same, but only cells from which at least `min_cells` traversable cells can be reached (steps as
  // A*'s): a robot in an inflated cell is not snapped onto an island of a few cells that the inflation of
  // two obstacles left between them, from which no path leads anywhere.
  int NearestTraversable(int cell, double radius_m, int min_cells) const;
  // Whether the straight segment between two cell centres crosses only traversable cells.
  bool LineOfSight(int a, int b) const;

 private:
  OccupancyGrid grid_;
  CostmapOptions options_;
  std::vector<bool> free_, obstacle_;
  std::vector<std::uint8_t> traversable_;  // bytes, not bits: every search step reads it
  std::vector<float> clearance_, step_cost_;
  // Assign's working storage, kept for the next Assign.
  std::vector<bool> occupied_;
  std::vector<double> distance_;
};

struct Path {
  std::vector<int> cells;  // start ... goal
  double length_m = 0;     // Euclidean length along the cells
  double cost = 0;         // the search's cost (length weighted by StepCost)
};

struct SearchStats {
  std::size_t expanded = 0;
};

// An open list entry of the searches below: a cell and its priority (A*'s f, Dijkstra's cost).
struct OpenEntry {
  double f;
  int cell;
  bool operator>(const OpenEntry& o) const { return f > o.f; }
};

// A*'s working storage, for a caller that searches often (the navigator) and keeps it, so that a search
// on a large map allocates (and page-faults) nothing. The result does not depend on it.
struct SearchWorkspace {
  std::vector<double> cost;
  std::vector<int> parent;
  std::vector<std::uint8_t> closed;
  std::vector<OpenEntry> open;
};

// A* from `start` to `goal` (both traversable, else nullopt) with the octile heuristic, which is
// admissible because every step cost is at least its length. `workspace`: storage to reuse (none: its own).
std::optional<Path> AStar(const Costmap& costmap, int start, int goal, SearchStats* stats = nullptr,
                          SearchWorkspace* workspace = nullptr);

// Cost-to-come from `start` to every traversable cell reachable from it (cost and length are those of
// the path A* would find), up to `max_cost` (infinity: no bound).
struct Wavefront {
  std::vector<float> cost;    // +inf where not reached
  std::vector<float> length;  // metres along the cheapest path
  std::vector<int> parent;    // -1 at the start and where not reached
  bool Reached(int cell) const { return cell >= 0 && cost[cell] < std::numeric_limits<float>::infinity(); }
  std::vector<int> PathTo(int cell) const;  // start ... cell (empty when not reached)

  // The search's working storage (tentative costs and lengths in double, the open list), kept so that a
  // wavefront searched into again allocates nothing.
  std::vector<double> work_cost, work_length;
  std::vector<OpenEntry> work_open;
};
Wavefront Dijkstra(const Costmap& costmap, int start, double max_cost = std::numeric_limits<double>::infinity());
// The same search into `*into`, reusing its storage (the result is the same as the one above).
void Dijkstra(const Costmap& costmap, int start, Wavefront* into,
              double max_cost = std::numeric_limits<double>::infinity());

// Shortens a cell path (string pulling): from the last kept cell, forward along the path while the straight
// segment to the next cell stays on traversable cells and comes no nearer to obstacles than the stretch of
// path it replaces (half a cell of slack), so corners are cut only where that keeps the clearance the
// search paid for; returned as cell centres, first and last cell included.
std::vector<std::pair<double, double>> ShortenPath(const Costmap& costmap, const std::vector<int>& cells);

}  // namespace ralc::grid
