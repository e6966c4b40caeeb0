#pragma once

// The frontier planner (the paper's "Frontier Planner", eq. 1): frontiers of the global occupancy grid
// found by the Wavefront Frontier Detector (Keidar & Kaminka, "Efficient frontier detection for robot
// exploration", IJRR 2014), split into clusters, each given a reachable target cell, and ranked by
//
//   C(F) = C_L + beta_angle * C_A + beta_switch * C_S - beta_gain * G
//
// C_L: the length of the cheapest path on the inflated map from the robot to the target (metres; one
//      Dijkstra wavefront from the robot gives exactly A*'s path length for every target at once);
// C_A: the turn the robot makes to set off along that path (radians, |heading of the path's first
//      0.5 m - robot yaw|): a differential drive pays for turning;
// C_S: 1 when the target differs from the previous one (farther than same_target_m), else 0;
// G:   the frontier cluster's size in cells.
//
// Frontier cells are known-free cells with a 4-neighbour that is unknown or neither free nor occupied
// (cells seen too little to be classified are the fringe of the map just as unknown ones are: a band of
// them at the end of the depth camera's range would otherwise hide every frontier), except an unclassified
// cell touching an occupied one (a wall's fringe: rays grazing it) and the cells of small enclosed pockets
// of unknown (max_pocket_m2: the inside of furniture). Both left the robot visiting dozens of places
// across the home that no look could resolve. WFD runs a breadth-first search
// over the known free space from the robot ("map-open" list) and, at each frontier cell it meets, a second one along
// the connected frontier cells ("frontier-open" list), so only the space the robot can see from where it is is scanned.
// Each cycle scans anew. The WFD itself is the small part (7 ms of a 75 ms cycle on a 1,088 m² map at 5 cm,
// `ralc bench planners`): the costmap and the wavefront over the whole grid are the rest, so keeping WFD's
// lists across map updates (incremental WFD) would not pay; the costmap's and wavefront's storage is kept.
//
// A cluster is unreachable when no traversable cell within reach_radius_m of any of its cells is reached
// by the wavefront; a target the navigator failed to reach is blacklisted (ReportFailure) and so is a
// cluster found unreachable unreachable_cycles cycles in a row, each with its reason. A blacklisted place
// is skipped while other frontiers are left and tried again when none is (a failure may have been
// transient: a pose correction, a map not yet settled), until it failed max_failures times. "No frontier"
// and "no reachable frontier" are explicit outcomes. A frontier flickering out of one map update keeps
// its place as the target (target_persistence_cycles).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "components/common/core/config.h"
#include "components/grid/core/costmap.h"
#include "components/pose_graph/core/se2.h"

namespace ralc::frontier {

using pose_graph::Pose2;

struct FrontierOptions {
  grid::CostmapOptions costmap;
  double beta_angle = 0.5;     // beta_1: metres of path per radian of turn
  double beta_switch = 1.0;    // beta_3: metres of path a change of target is worth
  double beta_gain = 0.02;     // beta_4: metres of path per frontier cell
  int min_frontier_cells = 6;  // smaller frontiers (sensor noise at wall corners) are ignored
  // An enclosed pocket of unknown smaller than this makes no frontier: the inside of furniture, whose faces
  // the depth camera never closes completely (a few free cells carved into them), and holes the map left
  // between observations. Looking at them again resolves nothing; a room, even a closet, is larger.
  double max_pocket_m2 = 1.0;
  double max_cluster_extent_m = 2.0;  // longer frontiers are cut into clusters of at most this length
  double reach_radius_m = 1.0;        // a target is a reachable cell within this of the frontier
  double same_target_m = 0.6;         // a target this close to the previous one is the same (no switch cost)
  double blacklist_radius_m = 0.6;    // around a blacklisted target
  int max_failures = 3;               // a blacklisted place is retried when nothing else is left, until this
  int unreachable_cycles = 3;         // a cluster unreachable this many cycles in a row is blacklisted
  // The previous target is kept while its frontier is missing from up to this many cycles in a row (and
  // it is still reachable): frontier cells flicker as cells near the classification thresholds change with
  // every map update, and without this the robot turned back and forth between two far-apart targets.
  int target_persistence_cycles = 3;

  static const common::config::Schema<FrontierOptions>& Schema();
};

struct Rect {
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;
  bool Contains(double x, double y) const { return x >= min_x && x <= max_x && y >= min_y && y <= max_y; }
};

struct Frontier {
  std::vector<int> cells;  // grid cells of the cluster
  double centroid_x = 0, centroid_y = 0;
  bool reachable = false;
  std::string reason;                 // why not a candidate ("" when it is)
  double target_x = 0, target_y = 0;  // where the robot goes (a reachable traversable cell)
  double path_length_m = 0;           // C_L
  double turn_rad = 0;                // C_A
  double switch_cost = 0;             // C_S (0 or 1)
  double gain = 0;                    // G (cells)
  double cost = 0;                    // C
};

enum class Outcome { kTarget, kNoFrontier, kNoReachableFrontier, kNoMap, kRobotNotInMap };
const char* ToString(Outcome o);

struct Proposal {
  Outcome outcome = Outcome::kNoMap;
  std::size_t best = 0;             // index into frontiers when outcome == kTarget
  std::vector<Frontier> frontiers;  // every cluster found, candidates and not
  std::string reason;               // one line: what was chosen or why nothing
  double scan_ms = 0;               // WFD + clustering + wavefront time
  const Frontier* target() const { return outcome == Outcome::kTarget ? &frontiers[best] : nullptr; }
};

struct BlacklistEntry {
  double x = 0, y = 0;
  std::string reason;  // the last failure's
  int failures = 1;    // soft below max_failures (retried when no other frontier is left), then for good
};

// Frontier cells (known free with an unknown or unclassified 4-neighbour, not counting an unclassified cell
// at a wall, nor a cell in `ignored`) grouped into connected frontiers by WFD from `start` (through known
// free cells), in discovery order. Exposed for tests.
std::vector<std::vector<int>> DetectFrontiers(const grid::Costmap& costmap, int start,
                                              const std::vector<bool>& ignored = {});

// The cells of every pocket of unknown or unclassified cells (4-connected) that is enclosed by known cells
// (it does not reach the grid's border) and smaller than max_area_m2.
std::vector<bool> SmallUnknownPockets(const grid::Costmap& costmap, double max_area_m2);

class FrontierPlanner {
 public:
  explicit FrontierPlanner(const FrontierOptions& options);

  // One planning cycle on `map` (the map frame) from the robot's pose; only frontier cells inside
  // `region` count when given, and none inside an `excluded` rectangle (completed regions). Remembers the
  // chosen target as the previous one (switch cost).
  Proposal Plan(const grid::OccupancyGrid& map, const Pose2& robot, const std::optional<Rect>& region = {},
                const std::vector<Rect>& excluded = {});

  // The navigator could not reach a target near (x, y): no frontier there is proposed again while others
  // are left (max_failures times), or never again when `for_good` (the robot was there and looked).
  void ReportFailure(double x, double y, const std::string& reason, bool for_good = false);
  // The target actually pursued (the explorer's goal), if it differs from the one proposed last.
  void SetPrevious(double x, double y);
  const std::vector<BlacklistEntry>& blacklist() const { return blacklist_; }

 private:
  const BlacklistEntry* Blacklisted(double x, double y) const;

  FrontierOptions options_;
  std::vector<BlacklistEntry> blacklist_;
  std::optional<std::pair<double, double>> previous_;
  std::pair<double, double> previous_centroid_{0, 0};  // of the previous target's frontier
  int previous_missing_ = 0;                           // cycles in a row without a frontier at previous_
  std::optional<Rect> last_region_;                    // a target is kept only within the same region
  std::vector<Rect> last_excluded_;                    // and the same excluded rectangles
  // Clusters unreachable in consecutive cycles, by centroid.
  std::vector<std::pair<std::pair<double, double>, int>> unreachable_streak_;
  // The costmap and the wavefront of the latest cycle, kept so that the next one reuses their storage
  // (on a 1,000 m² floor, fresh ones cost a third of the cycle in page faults and memset).
  grid::Costmap costmap_;
  grid::Wavefront wavefront_;
};

}  // namespace ralc::frontier
