#pragma once

// A run's evaluation (docs/evaluation.md): the files a SLAM or exploration run leaves in its directory,
// read back and scored with the metrics of metrics.h, one definition each:
//
//   ground_truth.csv   stamp_ns,x,y,yaw                 sim_probe / explorer (the simulator's poses)
//   odometry.csv       stamp_ns,x,y,yaw,...             vio (odometry_csv)
//   keyframes.csv      id,stamp_ns,x,y,yaw              pose_graph (keyframes_csv): final optimized poses
//   pose_graph.json    counts and every accepted loop closure with its stamps (pose_graph report_json)
//   sensing.json       submaps, scans (sensing report_json)
//   map.yaml/map.pgm   the mapper's map_server export (export_stem=DIR/map)
//
// Every file is optional; a metric whose inputs are missing is absent from the result (never zero).

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "components/common/core/clock.h"
#include "components/evaluation/core/metrics.h"
#include "sim_bridge/core/floor_plan.h"
#include "sim_bridge/core/render.h"

namespace ralc::evaluation {

struct StampedPose {
  common::TimeNs stamp_ns = 0;
  Pose2 pose;
  std::uint64_t id = 0;  // keyframes only
};

// A trajectory CSV: `stamp_ns,x,y,yaw[,...]`, or `id,stamp_ns,x,y,yaw` (keyframes; told by the header).
// InputError naming the file and line on a malformed row.
std::vector<StampedPose> ReadTrajectoryCsv(const std::string& path);

// The pose of `trajectory` (sorted by stamp) nearest to `stamp_ns` within `tolerance_ns`.
std::optional<Pose2> PoseAt(const std::vector<StampedPose>& trajectory, common::TimeNs stamp_ns,
                            common::TimeNs tolerance_ns = 30'000'000);

// An occupancy grid from a floor plan or a map_server file (occupied 100, free 0, unknown -1).
Grid GridFromPlan(const sim::FloorPlan& plan);
Grid ReadMapServerGrid(const std::string& yaml_path);

// One accepted loop closure: the older keyframe `from` to the newer `to`, measured as `measurement`
// (the pose of `to` in the frame of `from`).
struct ClosureRecord {
  std::uint64_t from = 0, to = 0;
  common::TimeNs from_stamp_ns = 0, to_stamp_ns = 0;
  Pose2 measurement;
};

struct ClosureBounds {
  double max_error_m = 0.25;   // a closure is false when its measurement is off the ground truth's relative
  double max_error_rad = 0.1;  // pose by more than either bound
};

struct ClosureScores {
  std::size_t accepted = 0, judged = 0, false_closures = 0;
  double max_error_m = 0, max_error_rad = 0;  // over the judged ones
};

// Judges each closure against the ground truth at its two stamps (closures without ground truth at both
// stamps are not judged).
ClosureScores JudgeClosures(const std::vector<ClosureRecord>& closures, const std::vector<StampedPose>& truth,
                            const ClosureBounds& bounds = {});

// The best rigid transform T_truth_estimate from keyframe positions matched to the ground truth by stamp
// (nullopt with fewer than 3 matches).
std::optional<Pose2> AlignToTruth(const std::vector<StampedPose>& keyframes, const std::vector<StampedPose>& truth);

struct EvaluateOptions {
  std::string reference_dir;  // a run of the same stack localized with ground truth (mIoU, mDTE)
  std::string plan;           // the plan the run was on: built-in name or file (coverage, map on walls)
  std::string plans_dir;      // where built-in plans live
  double robot_radius_m = 0.17;
  double rpe_segment_m = 10.0;
  double wall_tolerance_m = 0.1;  // "map on walls": occupied cells within this of the plan's walls
  ClosureBounds closure_bounds;
  RegistrationOptions registration;  // of the map onto the reference, after the trajectories' alignment
};

// Metrics by name (the keys of metrics.json; docs/evaluation.md lists them with their units).
using Metrics = std::map<std::string, double>;

// Everything the run directory allows. InputError when a file is present but malformed, or the options
// name a reference directory or plan that cannot be read.
Metrics EvaluateRun(const std::string& run_dir, const EvaluateOptions& options = {});

// The map as people see it (the paper's figures): occupied black, free light blue, unknown grey, the
// trajectory (map frame) in yellow dilated by the robot's radius with its centre line dark, the start as a
// green disc. Top row first, `pixels_per_cell` pixels per cell. Consecutive poses farther apart than
// `max_step_m` are not joined: the robot did not drive that line (a recovery's return to the dock and the
// restore of a checkpoint jump tens of metres; keyframes are 0.3 m apart).
sim::RgbImage RenderMap(const Grid& map, const std::vector<Pose2>& trajectory, int pixels_per_cell = 2,
                        double robot_radius_m = 0.17, double max_step_m = 1.5);

// The transform the map scores use between a run's map and its reference run's map (T_map_ref: from the
// trajectories' alignment with the ground truth, read from the two directories, refined by RegisterMaps
// on the two grids). nullopt when either run lacks keyframes.csv or ground_truth.csv with 3 matches.
std::optional<Pose2> MapFromReference(const std::string& run_dir, const Grid& map, const std::string& reference_dir,
                                      const Grid& ref, const RegistrationOptions& registration = {});

// The run's map over its reference (the paper's overlay figure), in the reference's cells: occupied in
// both black, only in the reference blue, only in the run's map red; free in the run's map light grey,
// free only in the reference pale blue; unknown to both white.
sim::RgbImage RenderOverlay(const Grid& map, const Grid& ref, const Pose2& T_map_ref, int pixels_per_cell = 2);

// `{"key": value, ...}` with the keys sorted, one per line.
std::string MetricsJson(const Metrics& metrics);

}  // namespace ralc::evaluation
