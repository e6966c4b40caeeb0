#pragma once

// The residual of a relative-pose factor and its analytic Jacobians; the n-ary factor of a dense
// marginalization built from them.
//
//   e = (Z^-1 * (T_i^-1 T_j)) as (x, y, theta):
//   e_xy    = R(-(theta_i + theta_z)) (t_j - t_i) - R(-theta_z) t_z
//   e_theta = wrap(theta_j - theta_i - theta_z)
//   r = L^T e, with Omega = L L^T, so that r^T r = e^T Omega e.
//
// Parameters: the poses of i and j as (x, y, theta), in the map frame. t_z, theta_z: the measurement (pose
// of j in the frame of i).

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <utility>
#include <vector>

#include "components/pose_graph/core/se2.h"

namespace ralc::pose_graph {

class RelativePoseCost : public ceres::SizedCostFunction<3, 3, 3> {
 public:
  RelativePoseCost(const Pose2& measurement, const Eigen::Matrix3d& information)
      : z_(measurement), sqrt_info_t_(Eigen::LLT<Eigen::Matrix3d>(information).matrixL().transpose()) {}

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const RelativeLinearization l = LinearizeRelative(params[0], params[1], z_);
    Eigen::Map<Eigen::Vector3d> r(residuals);
    r = sqrt_info_t_ * l.e;
    if (jacobians == nullptr) return true;
    using RowMajor3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
    if (jacobians[0] != nullptr) {
      Eigen::Map<RowMajor3> j0(jacobians[0]);
      j0 = sqrt_info_t_ * l.Ji;
    }
    if (jacobians[1] != nullptr) {
      Eigen::Map<RowMajor3> j1(jacobians[1]);
      j1 = sqrt_info_t_ * l.Jj;
    }
    return true;
  }

 private:
  Pose2 z_;
  Eigen::Matrix3d sqrt_info_t_;
};

// The n-ary factor of a dense marginalization (DenseFactor in graph.h): one (x, y, theta) block per node,
// the root first; analytic Jacobians from the relative ones.
class DenseMarginalCost : public ceres::CostFunction {
 public:
  DenseMarginalCost(std::vector<Pose2> measurements, Eigen::MatrixXd sqrt_information, Eigen::VectorXd offset = {})
      : z_(std::move(measurements)), s_(std::move(sqrt_information)), offset_(std::move(offset)) {
    set_num_residuals(static_cast<int>(s_.rows()));
    mutable_parameter_block_sizes()->assign(z_.size(), 3);
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const int n = static_cast<int>(z_.size());
    const int m = static_cast<int>(s_.rows());
    // e_0: the root against Z_0 is the relative error from the constant Z_0 with identity measurement.
    const double z0[3] = {z_[0].x, z_[0].y, z_[0].theta};
    std::vector<RelativeLinearization> l;
    l.reserve(n);
    l.push_back(LinearizeRelative(z0, params[0], Pose2{}));
    for (int k = 1; k < n; ++k) l.push_back(LinearizeRelative(params[0], params[k], z_[k]));
    Eigen::VectorXd e(3 * n);
    for (int k = 0; k < n; ++k) e.segment<3>(3 * k) = l[k].e;
    if (offset_.size() == e.size()) e -= offset_;
    Eigen::Map<Eigen::VectorXd> r(residuals, m);
    r = s_ * e;
    if (jacobians == nullptr) return true;
    using RowMajorX3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
    if (jacobians[0] != nullptr) {
      Eigen::Map<RowMajorX3> j0(jacobians[0], m, 3);
      j0 = s_.middleCols<3>(0) * l[0].Jj;
      for (int k = 1; k < n; ++k) j0 += s_.middleCols<3>(3 * k) * l[k].Ji;
    }
    for (int k = 1; k < n; ++k) {
      if (jacobians[k] == nullptr) continue;
      Eigen::Map<RowMajorX3> jk(jacobians[k], m, 3);
      jk = s_.middleCols<3>(3 * k) * l[k].Jj;
    }
    return true;
  }

 private:
  std::vector<Pose2> z_;
  Eigen::MatrixXd s_;
  Eigen::VectorXd offset_;
};

// The same residual for Ceres' automatic differentiation: the reference the analytic Jacobians are tested
// against, and the error term of the "plain" formulation `ralc bench pgo` compares with.
struct RelativePoseAutoDiff {
  RelativePoseAutoDiff(const Pose2& measurement, const Eigen::Matrix3d& information)
      : z(measurement), sqrt_info_t(Eigen::LLT<Eigen::Matrix3d>(information).matrixL().transpose()) {}

  template <class T>
  bool operator()(const T* pi, const T* pj, T* residual) const {
    using std::cos;
    using std::sin;
    const T phi = pi[2] + T(z.theta);
    const T dx = pj[0] - pi[0], dy = pj[1] - pi[1];
    const double cz = std::cos(z.theta), sz = std::sin(z.theta);
    T e[3];
    e[0] = cos(phi) * dx + sin(phi) * dy - T(cz * z.x + sz * z.y);
    e[1] = -sin(phi) * dx + cos(phi) * dy - T(-sz * z.x + cz * z.y);
    // Wrap to [-pi, pi) by a whole number of turns (a constant: its derivative is zero).
    const T raw = pj[2] - pi[2] - T(z.theta);
    e[2] = raw - T(2.0 * M_PI * std::floor((Value(raw) + M_PI) / (2.0 * M_PI)));
    for (int r = 0; r < 3; ++r) {
      residual[r] = T(sqrt_info_t(r, 0)) * e[0] + T(sqrt_info_t(r, 1)) * e[1] + T(sqrt_info_t(r, 2)) * e[2];
    }
    return true;
  }

  static double Value(double v) { return v; }
  template <class J, int N>
  static double Value(const ceres::Jet<J, N>& v) {
    return v.a;
  }

  Pose2 z;
  Eigen::Matrix3d sqrt_info_t;
};

}  // namespace ralc::pose_graph
