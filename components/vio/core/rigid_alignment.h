#pragma once

// 2D rigid alignment of matched point pairs with RANSAC: the transform T_a_b with a_i ≈ R b_i + t, its
// covariance from the inliers' noise, and which pairs agree. Used for frame-to-frame visual odometry and,
// with the same code, for the geometric verification of loop closures.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "components/pose_graph/core/se2.h"

namespace ralc::vio {

using pose_graph::Pose2;

struct PointPair {
  Eigen::Vector2d a;    // in frame a
  Eigen::Vector2d b;    // in frame b
  double sigma = 0.05;  // isotropic noise of a - (R b + t), metres (both points' noise combined)
  // Each point's covariance in its own frame, when known: a stereo feature is far better known across its
  // ray (bearing) than along it (range), and weighting by the full covariance is what lets the bearings
  // fix the rotation. Without them the isotropic sigma is used throughout.
  bool has_covariance = false;
  Eigen::Matrix2d cov_a = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d cov_b = Eigen::Matrix2d::Zero();
};

struct AlignmentOptions {
  int iterations = 100;        // RANSAC hypotheses (two pairs each)
  double inlier_sigmas = 3.0;  // a pair agrees when its residual is below this many of its sigmas
  int min_inliers = 5;
  double min_pair_separation_m = 0.3;  // the two points of a hypothesis must be this far apart
  std::uint64_t seed = 1;              // RANSAC's sampling: deterministic
};

struct AlignmentResult {
  bool ok = false;
  Pose2 T_a_b;                                               // (x, y, theta): a = R(theta) b + (x, y)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // over (x, y, theta) of T_a_b
  std::vector<int> inliers;                                  // indices into the pairs
  double rms_m = 0;                                          // of the inliers' residuals
  double rms_sigmas = 0;  // of the inliers' residuals in units of their sigma (about 1 when consistent)
};

// Weighted least-squares fit on the given pairs (all of them), closed form.
Pose2 FitRigid(const std::vector<PointPair>& pairs, const std::vector<int>& use);

// RANSAC over two-pair hypotheses, then a weighted refit on the inliers (twice, re-selecting inliers):
// closed form with the isotropic sigmas, then Gauss-Newton on the full covariances where the pairs have
// them. A pair agrees when its residual's Mahalanobis distance is below inlier_sigmas.
// ok = false when fewer than min_inliers agree.
AlignmentResult AlignRansac(const std::vector<PointPair>& pairs, const AlignmentOptions& options);

}  // namespace ralc::vio
