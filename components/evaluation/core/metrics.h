#pragma once

// Evaluation metrics, one definition each (docs/evaluation.md), reused by the scenario tests and the
// exploration benchmark:
//   - map classes from occupancy (occupied above occupied_threshold, free below free_threshold, else and
//     -1 unknown) and the resampling of a test map into the reference map's cells;
//   - IoU and DTE exactly as the paper's equations: per class c in {occupied, free}, over
//     D = {cells the reference knows}: IoU_c = |ref = c AND test = c| / |ref = c OR test = c|,
//     DTE_c = 1/|D| sum over D of |T_c - T_c,ref| with T_c the Euclidean distance (metres) to the nearest
//     cell of class c; mIoU and mDTE their means over the two classes;
//   - coverage: the share of the reference free space reachable from the start by the robot's footprint
//     that the map knows (free or occupied);
//   - ATE (RMS of position errors after the best rigid alignment) and RPE over a travelled distance.

#include <cstdint>
#include <vector>

#include "components/grid/core/distance_transform.h"
#include "components/grid/core/occupancy_grid.h"
#include "components/pose_graph/core/se2.h"

namespace ralc::evaluation {

using pose_graph::Pose2;

using Grid = grid::OccupancyGrid;

enum class CellClass : std::uint8_t { kUnknown, kFree, kOccupied };

struct ClassOptions {
  double occupied_threshold = 0.65;
  double free_threshold = 0.196;
};

std::vector<CellClass> Classify(const Grid& g, const ClassOptions& o = {});

// The test map's classes in the reference map's cells: each reference cell centre is mapped by
// T_test_ref (the reference frame in the test map's frame) and takes the class of the test cell it falls
// in (unknown outside the test map).
std::vector<CellClass> ResampleInto(const Grid& test, const Pose2& T_test_ref, const Grid& ref,
                                    const ClassOptions& o = {});

// Sub-cell registration of two maps: T_test_ref refined by a local grid search (shifts of up to
// max_shift_cells in steps of shift_step_cells, rotations up to max_rotation_rad in steps of
// rotation_step_rad) maximizing the share of the reference's occupied cells that fall on occupied test
// cells. Why: walls are one or two cells thick, so nearest-cell resampling of a perfect map shifted by half
// a cell scores an occupied IoU near 0.54 (measured on a reference map against itself); the trajectories'
// alignment is good to a few centimetres, not to the grid's phase.
struct RegistrationOptions {
  double max_shift_cells = 1.0;
  double shift_step_cells = 0.25;
  double max_rotation_rad = 0.006;
  double rotation_step_rad = 0.002;
};

Pose2 RegisterMaps(const Grid& test, const Grid& ref, const Pose2& T_test_ref, const RegistrationOptions& r = {},
                   const ClassOptions& o = {});

struct MapScores {
  double iou_occupied = 0, iou_free = 0, miou = 0;
  double dte_occupied_m = 0, dte_free_m = 0, mdte_m = 0;
  std::size_t known_reference_cells = 0;
};

// Both class vectors over the same width x height cells (the reference's) of `resolution_m`.
MapScores CompareMaps(const std::vector<CellClass>& test, const std::vector<CellClass>& ref, int width, int height,
                      double resolution_m);

// The exact Euclidean distance transform (common/core/distance_transform.h).
using grid::DistanceTransform;

// Share of the cells reachable from `start` (map coordinates of ref) through cells the robot's disc of
// `robot_radius_m` fits in (reference free space), that `test` knows.
double Coverage(const std::vector<CellClass>& test, const std::vector<CellClass>& ref, const Grid& ref_grid,
                double start_x, double start_y, double robot_radius_m);

struct TrajectoryScores {
  double ate_m = 0;    // RMS position error after the best rigid alignment
  double rpe_m = 0;    // mean translation error of the relative motion over `segment_m` of travel
  double rpe_rad = 0;  // and of its rotation
  std::size_t poses = 0;
};

// Matched poses (same index = same time).
TrajectoryScores CompareTrajectories(const std::vector<Pose2>& estimate, const std::vector<Pose2>& truth,
                                     double segment_m = 10.0);

}  // namespace ralc::evaluation
