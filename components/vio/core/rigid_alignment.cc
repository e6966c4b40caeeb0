#include "components/vio/core/rigid_alignment.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace ralc::vio {

namespace {

Eigen::Vector2d Apply(const Pose2& t, const Eigen::Vector2d& p) {
  const double c = std::cos(t.theta), s = std::sin(t.theta);
  return {c * p.x() - s * p.y() + t.x, s * p.x() + c * p.y() + t.y};
}

// The information (inverse covariance) of a - (R b + t) for pair p at rotation theta.
Eigen::Matrix2d Weight(const PointPair& p, double theta) {
  if (!p.has_covariance) return Eigen::Matrix2d::Identity() / (p.sigma * p.sigma);
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(theta).toRotationMatrix();
  return (p.cov_a + R * p.cov_b * R.transpose()).inverse();
}

double Mahalanobis2(const PointPair& p, const Pose2& t) {
  const Eigen::Vector2d r = p.a - Apply(t, p.b);
  return r.dot(Weight(p, t.theta) * r);
}

std::vector<int> Inliers(const std::vector<PointPair>& pairs, const Pose2& t, double k) {
  std::vector<int> in;
  for (int i = 0; i < static_cast<int>(pairs.size()); ++i) {
    if (Mahalanobis2(pairs[i], t) <= k * k) in.push_back(i);
  }
  return in;
}

// d (R b + t) / d (x, y, theta).
Eigen::Matrix<double, 2, 3> ApplyJacobian(const Pose2& t, const Eigen::Vector2d& b) {
  const double c = std::cos(t.theta), s = std::sin(t.theta);
  Eigen::Matrix<double, 2, 3> J;
  J << 1, 0, -s * b.x() - c * b.y(),  //
      0, 1, c * b.x() - s * b.y();
  return J;
}

// The isotropic closed-form fit, refined by Gauss-Newton on the full covariances when the pairs have them.
Pose2 Fit(const std::vector<PointPair>& pairs, const std::vector<int>& use) {
  Pose2 t = FitRigid(pairs, use);
  if (use.empty() || !pairs[use.front()].has_covariance) return t;
  for (int it = 0; it < 5; ++it) {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (const int i : use) {
      const Eigen::Matrix<double, 2, 3> J = ApplyJacobian(t, pairs[i].b);
      const Eigen::Matrix2d W = Weight(pairs[i], t.theta);
      H += J.transpose() * W * J;
      g += J.transpose() * W * (pairs[i].a - Apply(t, pairs[i].b));
    }
    const Eigen::Vector3d d = H.ldlt().solve(g);
    if (!d.allFinite()) break;
    t = Pose2{t.x + d.x(), t.y + d.y(), pose_graph::WrapAngle(t.theta + d.z())};
    if (d.norm() < 1e-9) break;
  }
  return t;
}

}  // namespace

Pose2 FitRigid(const std::vector<PointPair>& pairs, const std::vector<int>& use) {
  // Weighted centroids, then the rotation from the weighted cross-covariance (2D Kabsch).
  double wsum = 0;
  Eigen::Vector2d ca = Eigen::Vector2d::Zero(), cb = Eigen::Vector2d::Zero();
  for (const int i : use) {
    const double w = 1.0 / (pairs[i].sigma * pairs[i].sigma);
    wsum += w;
    ca += w * pairs[i].a;
    cb += w * pairs[i].b;
  }
  if (wsum <= 0) return Pose2{};
  ca /= wsum;
  cb /= wsum;
  double sxx = 0, sxy = 0;  // sum w (b' x a') and (b' . a')
  for (const int i : use) {
    const double w = 1.0 / (pairs[i].sigma * pairs[i].sigma);
    const Eigen::Vector2d a = pairs[i].a - ca, b = pairs[i].b - cb;
    sxy += w * (b.x() * a.y() - b.y() * a.x());
    sxx += w * (b.x() * a.x() + b.y() * a.y());
  }
  const double theta = std::atan2(sxy, sxx);
  const double c = std::cos(theta), s = std::sin(theta);
  const Eigen::Vector2d t = ca - Eigen::Vector2d(c * cb.x() - s * cb.y(), s * cb.x() + c * cb.y());
  return Pose2{t.x(), t.y(), pose_graph::WrapAngle(theta)};
}

AlignmentResult AlignRansac(const std::vector<PointPair>& pairs, const AlignmentOptions& options) {
  AlignmentResult result;
  const int n = static_cast<int>(pairs.size());
  if (n < std::max(2, options.min_inliers)) return result;
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  std::vector<int> best;
  for (int it = 0; it < options.iterations; ++it) {
    const int i = pick(rng), j = pick(rng);
    if (i == j) continue;
    if ((pairs[i].b - pairs[j].b).norm() < options.min_pair_separation_m) continue;
    // Two pairs fix a rigid transform; their spans must agree in length for a consistent hypothesis.
    const double la = (pairs[i].a - pairs[j].a).norm(), lb = (pairs[i].b - pairs[j].b).norm();
    if (std::abs(la - lb) > options.inlier_sigmas * (pairs[i].sigma + pairs[j].sigma)) continue;
    const Pose2 t = FitRigid(pairs, {i, j});
    std::vector<int> in = Inliers(pairs, t, options.inlier_sigmas);
    if (in.size() > best.size()) best = std::move(in);
  }
  if (static_cast<int>(best.size()) < options.min_inliers) return result;
  Pose2 t = Fit(pairs, best);
  for (int round = 0; round < 2; ++round) {
    std::vector<int> in = Inliers(pairs, t, options.inlier_sigmas);
    if (static_cast<int>(in.size()) < options.min_inliers) return result;
    best = std::move(in);
    t = Fit(pairs, best);
  }
  // Covariance of (x, y, theta) from the Gauss-Newton information of the weighted residuals
  // r_i = a_i - (R b_i + t): d r / d (x, y) = -I, d r / d theta = -R' b_i.
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  double sq = 0, sq_w = 0;
  for (const int i : best) {
    const Eigen::Matrix<double, 2, 3> J = ApplyJacobian(t, pairs[i].b);
    const Eigen::Matrix2d W = Weight(pairs[i], t.theta);
    const Eigen::Vector2d r = pairs[i].a - Apply(t, pairs[i].b);
    info += J.transpose() * W * J;
    sq += r.squaredNorm();
    sq_w += r.dot(W * r);
  }
  Eigen::LDLT<Eigen::Matrix3d> ldlt(info);
  if (ldlt.info() != Eigen::Success || (ldlt.vectorD().array() <= 1e-12).any()) return result;
  result.ok = true;
  result.T_a_b = t;
  result.covariance = ldlt.solve(Eigen::Matrix3d::Identity());
  result.inliers = std::move(best);
  result.rms_m = std::sqrt(sq / result.inliers.size());
  result.rms_sigmas = std::sqrt(sq_w / result.inliers.size());
  return result;
}

}  // namespace ralc::vio
