#pragma once

// The residual of a relative-pose factor and its analytic Jacobians.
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

#include "components/pose_graph/core/se2.h"

namespace ralc::pose_graph {

class RelativePoseCost : public ceres::SizedCostFunction<3, 3, 3> {
 public:
  RelativePoseCost(const Pose2& measurement, const Eigen::Matrix3d& information)
      : z_(measurement), sqrt_info_t_(Eigen::LLT<Eigen::Matrix3d>(information).matrixL().transpose()) {}

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const double* pi = params[0];
    const double* pj = params[1];
    const double phi = pi[2] + z_.theta;
    const double c = std::cos(phi), s = std::sin(phi);
    const double dx = pj[0] - pi[0], dy = pj[1] - pi[1];
    const double cz = std::cos(z_.theta), sz = std::sin(z_.theta);
    // R(-phi) (t_j - t_i) - R(-theta_z) t_z
    Eigen::Vector3d e;
    e(0) = c * dx + s * dy - (cz * z_.x + sz * z_.y);
    e(1) = -s * dx + c * dy - (-sz * z_.x + cz * z_.y);
    e(2) = WrapAngle(pj[2] - pi[2] - z_.theta);
    Eigen::Map<Eigen::Vector3d> r(residuals);
    r = sqrt_info_t_ * e;
    if (jacobians == nullptr) return true;
    // d e / d pose_i and d e / d pose_j (3 x 3 each, row major for Ceres).
    Eigen::Matrix3d Ji, Jj;
    Ji << -c, -s, -s * dx + c * dy,  //
        s, -c, -c * dx - s * dy,     //
        0, 0, -1;
    Jj << c, s, 0,  //
        -s, c, 0,   //
        0, 0, 1;
    using RowMajor3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
    if (jacobians[0] != nullptr) {
      Eigen::Map<RowMajor3> j0(jacobians[0]);
      j0 = sqrt_info_t_ * Ji;
    }
    if (jacobians[1] != nullptr) {
      Eigen::Map<RowMajor3> j1(jacobians[1]);
      j1 = sqrt_info_t_ * Jj;
    }
    return true;
  }

 private:
  Pose2 z_;
  Eigen::Matrix3d sqrt_info_t_;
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
