#pragma once

// The ALC planner's uncertainty reduction (the paper's eq. for Delta U): for a hypothetical loop closure
// between the robot's pose r and a candidate's pose t, with Sigma the 6x6 joint marginal covariance of
// (r, t) from the pose graph, H = [J_r J_t] the Jacobian of their relative pose and R the expected
// closure noise,
//
//   S = H Sigma H^T + R,     Delta U = det Sigma_- / det Sigma_+ = det S / det R,
//
// where Sigma_+ = Sigma - Sigma H^T S^-1 H Sigma is the joint covariance after the closure (the matrix
// determinant lemma turns the 6x6 ratio into a 3x3 one). Delta U >= 1; it is large when the two poses
// are uncertain relative to each other, i.e. when a closure there would take out much drift.

#include <Eigen/Core>

#include "components/pose_graph/core/se2.h"

namespace ralc::alc_planner {

using pose_graph::Pose2;

struct UncertaintyReduction {
  double ratio = 1;      // det S / det R
  double log_ratio = 0;  // its logarithm (the planner compares these)
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
};

// `joint`: the covariance of (r, t) as (x_r, y_r, theta_r, x_t, y_t, theta_t); `R`: the expected noise of
// a closure between them (positive definite). Throws std::invalid_argument when R is not.
UncertaintyReduction ComputeUncertaintyReduction(const Pose2& robot, const Pose2& target,
                                                 const Eigen::Matrix<double, 6, 6>& joint, const Eigen::Matrix3d& R);

}  // namespace ralc::alc_planner
