#pragma once

// Per-keyframe local submaps from depth scans (the paper's "Mapping" front end): each scan's rays are
// inserted into the current submap's OctoMap OcTree with ray casting (free space along every ray, the
// endpoint occupied; a ray without return marks free space up to max_range_m), in the frame of the
// keyframe that opened the submap, and the submap is projected to a 2D occupancy grid (5 cm cells as in
// the paper). A new submap opens at a keyframe every keyframes_per_submap keyframes or when the robot is
// submap_distance_m from the current submap's origin, so revisiting a place adds submaps; their count is a
// reported metric. Scans are placed by the odometry at their stamp (interpolated), relative to the
// submap's keyframe pose in the same odom frame; the pose graph moves submaps later, never their insides.

#include <octomap/OcTree.h>

#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <vector>

#include "components/common/core/clock.h"
#include "components/common/core/config.h"
#include "components/common/core/depth_row.h"
#include "components/grid/core/occupancy_grid.h"
#include "components/pose_graph/core/se2.h"

namespace ralc::sensing {

using common::TimeNs;
using pose_graph::Pose2;

struct SensingOptions {
  std::int64_t first_submap_id = 0;  // a resumed run goes on after the checkpoint's ids
  double resolution_m = 0.05;
  int keyframes_per_submap = 5;
  double submap_distance_m = 1.5;
  double max_range_m = 4.0;  // rays without return mark free space up to here
  double prob_hit = 0.7;
  double prob_miss = 0.4;
  double clamp_min = 0.12;
  double clamp_max = 0.97;
  std::vector<double> depth_mount{0.12, 0.0, 0.0};  // depth camera in the base frame: [x, y, yaw]
  double max_odometry_gap_s = 0.5;                  // a scan further than this from any odometry sample is dropped
  // The robot's own disc is free space (the robot stands in it): at every scan the cells within this of
  // the base are updated as free, so the map knows where the robot is and has been even where the
  // forward-looking camera never looked (behind the start, the first 0.3 m ahead). 0: off.
  double footprint_radius_m = 0.17;

  static const common::config::Schema<SensingOptions>& Schema();
};

using Scan = common::DepthRow;

using Grid = grid::OccupancyGrid;

struct SubmapData {
  std::uint64_t submap_id = 0;
  std::uint64_t keyframe_id = 0;  // the keyframe whose base frame the grid is in
  TimeNs stamp_ns = 0;            // of the last scan inserted
  std::size_t scans = 0;
  bool finished = false;  // no more scans go in
  Grid grid;
};

struct SensingStats {
  std::uint64_t scans_inserted = 0;
  std::uint64_t scans_dropped = 0;  // no odometry near their stamp, or before the first keyframe
  std::uint64_t rays = 0;
  std::uint64_t submaps = 0;
};

class SubmapBuilder {
 public:
  explicit SubmapBuilder(const SensingOptions& options);
  ~SubmapBuilder();

  void AddOdometry(TimeNs stamp, const Pose2& T_odom_base);
  // A keyframe from vio; may close the current submap and open the next (anchored at this keyframe).
  void AddKeyframe(std::uint64_t keyframe_id, TimeNs stamp, const Pose2& T_odom_base);
  // Buffered until the odometry covers its stamp.
  void AddScan(Scan scan);

  // Inserts what can be inserted; returns the submaps finished since the last call and, with
  // include_active, the current one as a snapshot if it changed since it was last returned — projected to
  // 2D.
  std::vector<SubmapData> Flush(bool include_active = true);

  const SensingStats& stats() const { return stats_; }

 private:
  struct Active;
  std::optional<Pose2> OdometryAt(TimeNs t) const;
  void Insert(const Scan& scan, const Pose2& T_odom_base);
  SubmapData Project(const Active& a, bool finished) const;

  SensingOptions options_;
  std::deque<std::pair<TimeNs, Pose2>> odometry_;
  std::deque<Scan> scans_;
  std::unique_ptr<Active> active_;
  std::vector<SubmapData> out_;
  std::uint64_t next_submap_id_ = 0;
  int keyframes_in_active_ = 0;
  SensingStats stats_;
};

// The OcTree's z = 0 slab as a 2D grid over its bounding box (exposed for tests).
Grid ProjectTree(const octomap::OcTree& tree, double resolution_m);

}  // namespace ralc::sensing
