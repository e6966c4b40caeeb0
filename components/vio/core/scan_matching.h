#pragma once

// Aligning two rows of a depth camera (a fan of rays) by point-to-line ICP: the current scan's points are
// moved onto the lines through neighbouring points of the reference scan, from a predicted relative pose,
// by Gauss-Newton with each pair weighted by both points' range noise (and a little for the line model)
// and a Huber kernel. The result is the current base frame in the reference base frame with its
// covariance (the inverse of the weighted normal matrix): against a single flat wall only the heading and
// the distance to the wall are constrained, and the covariance says so (a large variance along the wall).
// Visual odometry loses its features in front of a bare wall, where this still holds the heading.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "components/common/core/depth_row.h"
#include "components/pose_graph/core/se2.h"

namespace ralc::vio {

using pose_graph::Pose2;

using DepthRow = common::DepthRow;

// Range noise sigma(r) = base + quad * r^2 (the simulator's depth camera model).
struct DepthNoise {
  double base_m = 0.002;
  double quad_per_m = 0.0025;
  double Sigma(double r) const { return base_m + quad_per_m * r * r; }
};

struct ScanPoint {
  Eigen::Vector2d p;   // base frame
  double sigma = 0;    // of its range
  int ray = 0;         // its index in the row (neighbours for the normals)
  double bearing = 0;  // of its ray in the sensor frame
};

// The row's valid returns in the base frame (`mount`: the sensor in the base frame).
std::vector<ScanPoint> ScanPoints(const DepthRow& row, const Pose2& mount, const DepthNoise& noise);

struct ScanMatchOptions {
  double gate_m = 0.15;  // a pair's points are at most this far apart (after the first iteration: 3 rms, >= 5 cm)
  double max_neighbour_m = 0.2;  // a reference point's line goes through neighbours at most this far
  double line_sigma_m = 0.01;    // the line model's own error, added to the points' noise
  double huber_sigmas = 2.0;     // Huber threshold in sigmas
  int iterations = 20;
  int min_pairs = 20;
  double max_rms_m = 0.04;  // of the point-to-line distances at the end
  // The sensor in the base frame: a current point is paired only when it lies inside the reference
  // row's field of view (its bearing from the reference sensor within the reference's extreme rays,
  // less fov_margin_rad); points the reference never covered would pair with its edge. (Measured on 15
  // turns of 0.25-0.35 rad: worst heading error the same with and without, 0.009 rad.)
  Pose2 mount;
  double fov_margin_rad = 0.02;
};

// Why an alignment failed: the rows saw too little (few returns, few pairs within the gate) or what they
// saw did not fit together (a poor fit: walls that do not line up).
enum class ScanFailure { kNone, kFewReturns, kFewPairs, kPoorFit };

struct ScanAlignment {
  bool ok = false;
  ScanFailure failure = ScanFailure::kNone;
  Pose2 T;  // the current base frame in the reference base frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  int pairs = 0;  // at the last iteration (also when it failed)
  double rms_m = 0;
  std::string why;  // when not ok
};

ScanAlignment AlignScans(const std::vector<ScanPoint>& reference, const std::vector<ScanPoint>& current,
                         const Pose2& predicted, const ScanMatchOptions& options = ScanMatchOptions{});

// Free-space consistency of two rows under a relative pose T (the current base frame in the reference
// base frame): every return of one row that falls inside the other's field of view is looked up along the
// other's ray at its bearing. A return nearer than what that ray saw (by margin_m plus 3 sigma of both
// ranges, against the nearest of the ray and its `window` neighbours either side) lies in space the
// other row saw empty: under T the two views contradict each other. Rays without a return (+inf) saw
// empty space out to range_max_m. Both directions are counted. Unlike AlignScans this needs no overlap
// of surfaces: two views of different walls agree as long as neither sees through the other's.
struct FreeSpaceOptions {
  Pose2 mount;             // the sensor in the base frame
  double margin_m = 0.10;  // beyond the range noise: the relative pose's own error
  int window = 2;          // neighbouring rays either side (depth edges)
};
struct FreeSpaceCheck {
  int in_view = 0;     // returns inside the other row's field of view and range
  int violations = 0;  // of those, in space the other row saw empty
};
FreeSpaceCheck CheckFreeSpace(const DepthRow& reference, const DepthRow& current, const Pose2& T,
                              const DepthNoise& noise, const FreeSpaceOptions& options);

}  // namespace ralc::vio
