#include "components/alc_planner/core/uncertainty.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <stdexcept>

namespace ralc::alc_planner {

UncertaintyReduction ComputeUncertaintyReduction(const Pose2& robot, const Pose2& target,
                                                 const Eigen::Matrix<double, 6, 6>& joint, const Eigen::Matrix3d& R) {
  const Eigen::LLT<Eigen::Matrix3d> r_llt(R);
  if (r_llt.info() != Eigen::Success) throw std::invalid_argument("closure noise R is not positive definite");
  // The Jacobian of the relative pose at the current estimate (the measurement equal to it).
  const pose_graph::RelativeLinearization l =
      pose_graph::LinearizeRelative(robot, target, pose_graph::Between(robot, target));
  Eigen::Matrix<double, 3, 6> H;
  H << l.Ji, l.Jj;
  UncertaintyReduction u;
  u.S = H * joint * H.transpose() + R;
  u.S = 0.5 * (u.S + u.S.transpose());
  const Eigen::LLT<Eigen::Matrix3d> s_llt(u.S);
  // log det from the Cholesky factors (stable for small and large determinants).
  auto log_det = [](const Eigen::LLT<Eigen::Matrix3d>& llt) {
    double s = 0;
    for (int i = 0; i < 3; ++i) s += 2.0 * std::log(llt.matrixL()(i, i));
    return s;
  };
  if (s_llt.info() != Eigen::Success) throw std::invalid_argument("H Sigma H^T + R is not positive definite");
  u.log_ratio = log_det(s_llt) - log_det(r_llt);
  u.ratio = std::exp(u.log_ratio);
  return u;
}

}  // namespace ralc::alc_planner
