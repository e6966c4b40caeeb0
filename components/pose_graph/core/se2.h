#pragma once

// SE(2) poses as (x, y, theta): T_a_b is frame b in frame a. Angles in radians, wrapped to [-pi, pi).

#include <Eigen/Core>
#include <cmath>

namespace ralc::pose_graph {

inline double WrapAngle(double a) {
  a = std::fmod(a + M_PI, 2.0 * M_PI);
  if (a < 0) a += 2.0 * M_PI;
  return a - M_PI;
}

struct Pose2 {
  double x = 0;
  double y = 0;
  double theta = 0;

  // this ∘ b: b expressed in this pose's parent frame.
  Pose2 operator*(const Pose2& b) const {
    const double c = std::cos(theta), s = std::sin(theta);
    return Pose2{x + c * b.x - s * b.y, y + s * b.x + c * b.y, WrapAngle(theta + b.theta)};
  }
  Pose2 Inverse() const {
    const double c = std::cos(theta), s = std::sin(theta);
    return Pose2{-c * x - s * y, s * x - c * y, WrapAngle(-theta)};
  }
  Eigen::Vector3d ToVector() const { return {x, y, theta}; }
  static Pose2 FromVector(const Eigen::Vector3d& v) { return Pose2{v.x(), v.y(), WrapAngle(v.z())}; }
};

// T_i^-1 T_j: pose j in the frame of pose i.
inline Pose2 Between(const Pose2& i, const Pose2& j) { return i.Inverse() * j; }

// The residual of a relative measurement z of j from i: (Z^-1 * (T_i^-1 T_j)) as (x, y, theta), theta
// wrapped. This is the error of g2o's EDGE_SE2 (and of Ceres' pose_graph_2d), which the reference chi2
// values of the public datasets use.
inline Eigen::Vector3d RelativeError(const Pose2& i, const Pose2& j, const Pose2& z) {
  return Between(z, Between(i, j)).ToVector();
}

// The unwhitened error e and its Jacobians d e / d pose_i, d e / d pose_j at (pi, pj), pi and pj as
// (x, y, theta).
struct RelativeLinearization {
  Eigen::Vector3d e;
  Eigen::Matrix3d Ji, Jj;
};

inline RelativeLinearization LinearizeRelative(const double* pi, const double* pj, const Pose2& z) {
  const double phi = pi[2] + z.theta;
  const double c = std::cos(phi), s = std::sin(phi);
  const double dx = pj[0] - pi[0], dy = pj[1] - pi[1];
  const double cz = std::cos(z.theta), sz = std::sin(z.theta);
  RelativeLinearization l;
  // R(-phi) (t_j - t_i) - R(-theta_z) t_z
  l.e(0) = c * dx + s * dy - (cz * z.x + sz * z.y);
  l.e(1) = -s * dx + c * dy - (-sz * z.x + cz * z.y);
  l.e(2) = WrapAngle(pj[2] - pi[2] - z.theta);
  l.Ji << -c, -s, -s * dx + c * dy,  //
      s, -c, -c * dx - s * dy,       //
      0, 0, -1;
  l.Jj << c, s, 0,  //
      -s, c, 0,     //
      0, 0, 1;
  return l;
}

inline RelativeLinearization LinearizeRelative(const Pose2& pi, const Pose2& pj, const Pose2& z) {
  const double a[3] = {pi.x, pi.y, pi.theta}, b[3] = {pj.x, pj.y, pj.theta};
  return LinearizeRelative(a, b, z);
}

// A relative pose's covariance over (x, y, theta) as the relative pose itself is expressed (translation in
// the frame of `from`), turned into the frame of the factor's error (g2o's EDGE_SE2 convention, which
// RelativeError and every factor's information use): e_xy = R(-theta_z) (t - t_z), so the translation
// block is rotated by -theta_z. Needed whenever a covariance from elsewhere becomes a factor's information.
inline Eigen::Matrix3d ErrorFrameCovariance(const Eigen::Matrix3d& cov, double theta_z) {
  const double c = std::cos(theta_z), s = std::sin(theta_z);
  Eigen::Matrix3d R;
  R << c, s, 0,  //
      -s, c, 0,  //
      0, 0, 1;
  return R * cov * R.transpose();
}

}  // namespace ralc::pose_graph
