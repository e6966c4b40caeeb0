#pragma once

// The region manager (paper, "Region Based Exploration"): the regions of an R-ALC exploration, their
// phases and which keyframes belong to them. Pure C++ (no DDS); the node (node/region_manager_node.h)
// follows the explorer's state and asks the pose graph to marginalize.
//
//   region 1 opens at the dock: (W_min, H_min) around the robot;
//   discovery:  the region grows with the robot (region.h's Grow) while the robot is within its reach —
//               the rectangle of every point a region of at most (W_max, H_max) containing the current
//               one could cover: [x_max - W_max, x_min + W_max] x [y_max - H_max, y_min + H_max] — and
//               the frontier planner counts the frontiers inside the reach. (Our reading: frontiers only
//               inside the small initial rectangle would leave a robot whose depth camera sees past it
//               with none at all, and it would never move to make the region grow.) A robot outside the
//               reach (on its way to a region) does not drag it; growth never reaches into a completed
//               region the rectangle did not overlap before;
//   refinement: the explorer found no frontier left in it; the region keeps its rectangle;
//   completed:  the PGS tour is over; the pose graph marginalizes its keyframes except its anchors and
//               the checkpointer saves (issue #8);
//   next region: W_min x H_min centred on the frontier the frontier planner chose outside every completed
//               region (the nearest by path, its cost eq. 1), then pushed out of each completed region it
//               overlaps by the smallest shift along x or y that keeps the frontier inside it — so it opens
//               next to the completed ones, towards the remaining frontiers. When no shift keeps the
//               frontier inside (a frontier in a corner between completed regions), the overlap stays.
//
// Keyframes: a keyframe belongs to the region that is in discovery or refinement when it is first seen,
// if its position is inside that region's rectangle and inside no completed one; any other keyframe
// (the drive to the next region, a pass through a completed region, the global stabilization) is
// transitional and belongs to no region. Marginalization goes by rectangle (the pose graph's current
// positions), so a transitional keyframe inside a completed region is marginalized the next time a region
// completes (the node asks for every completed region then; anchors stay).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "components/common/core/clock.h"
#include "components/common/core/config.h"
#include "components/region_manager/core/region.h"

namespace ralc::checkpoint {
class RegionState;
}

namespace ralc::region_manager {

struct RegionManagerOptions {
  RegionSize size;
  int max_anchors = 3;      // keyframes a completed region keeps in the pose graph
  bool marginalize = true;  // false: the ralc-nomarg method (regions, no marginalization)

  static const common::config::Schema<RegionManagerOptions>& Schema();
};

enum class RegionPhase { kDiscovery, kRefinement, kCompleted };
const char* ToString(RegionPhase p);

struct Region {
  std::uint32_t id = 0;
  Rect rect;
  RegionPhase phase = RegionPhase::kDiscovery;
  std::vector<std::uint64_t> keyframes;
  std::vector<std::uint64_t> anchors;  // after marginalization
  common::TimeNs opened_ns = 0, completed_ns = 0;
};

// The reach of a region in discovery (above); the rectangle itself otherwise.
Rect Reach(const Region& region, const RegionSize& size);

// The rectangle of a new region around `focus`, pushed out of `completed` (the policy above).
Rect PlaceNextRegion(const Point& focus, const std::vector<Rect>& completed, const RegionSize& size);

class RegionManager {
 public:
  explicit RegionManager(const RegionManagerOptions& options);

  // Region 1 around the robot. std::logic_error when regions exist already.
  const Region& OpenFirst(const Point& robot, common::TimeNs now);
  // The next region towards `frontier`. std::logic_error while a region is open (not completed).
  const Region& OpenNext(const Point& frontier, common::TimeNs now);
  // The robot is at `robot`: the active region grows if it is in discovery and the robot inside it or
  // within r of it. True when the rectangle changed.
  bool Update(const Point& robot);
  // The active region `id` enters refinement / is completed. False (nothing changes) when `id` is not the
  // active region or the phase does not follow.
  bool BeginRefinement(std::uint32_t id);
  bool Complete(std::uint32_t id, common::TimeNs now);
  void SetAnchors(std::uint32_t id, const std::vector<std::uint64_t>& anchors);

  // A keyframe first seen at `p` (the rule above); returns the region id it joined, 0 for none.
  std::uint32_t AddKeyframe(std::uint64_t keyframe_id, const Point& p);
  bool InsideCompleted(const Point& p) const;

  const Region* active() const;  // in discovery or refinement, nullptr between regions
  const std::vector<Region>& regions() const { return regions_; }
  std::vector<Rect> CompletedRects() const;
  std::size_t completed_count() const;
  const RegionManagerOptions& options() const { return options_; }

  // The regions for a checkpoint (checkpoint.proto's RegionState; region_manager_checkpoint.cc), and
  // back. Restore: std::invalid_argument, nothing changed, unless ids run 1, 2, ... with at most the
  // last one open (discovery or refinement) and every rectangle has a positive size.
  void Snapshot(checkpoint::RegionState* out) const;
  void Restore(const checkpoint::RegionState& s);

 private:
  Region* active_mut();
  RegionManagerOptions options_;
  std::vector<Region> regions_;
};

}  // namespace ralc::region_manager
