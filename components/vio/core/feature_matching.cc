#include "components/vio/core/feature_matching.h"

#include <algorithm>
#include <cmath>

namespace ralc::vio {

using pose_graph::WrapAngle;

Eigen::Vector2d FeaturePoint(const Feature& f) {
  return Eigen::Vector2d(f.range_m * std::cos(f.bearing_rad), f.range_m * std::sin(f.bearing_rad));
}

double FeatureNoise::RangeSigma(const Feature& f) const {
  return range_base_m + range_prop * f.range_m + range_quad_per_m * f.range_m * f.range_m;
}

double FeatureNoise::Sigma(const Feature& f) const { return std::hypot(RangeSigma(f), f.range_m * bearing_rad); }

Eigen::Matrix2d FeatureNoise::Covariance(const Feature& f) const {
  const double sr = RangeSigma(f);
  const double st = std::max(f.range_m * bearing_rad, 1e-4);
  const Eigen::Vector2d u(std::cos(f.bearing_rad), std::sin(f.bearing_rad)), v(-u.y(), u.x());
  return sr * sr * u * u.transpose() + st * st * v * v.transpose();
}

FrameAlignment MatchAndAlign(const std::vector<Feature>& reference, const std::vector<Feature>& current,
                             const Pose2& predicted_base, const Pose2& mount, const FeatureNoise& noise,
                             const MatchGate& gate, const AlignmentOptions& ransac) {
  const Pose2 cam = mount.Inverse() * predicted_base * mount;  // reference camera <- current camera
  const double c = std::cos(cam.theta), s = std::sin(cam.theta);
  struct Candidate {
    double d;
    int ref, cur;
  };
  std::vector<Candidate> candidates;
  for (int j = 0; j < static_cast<int>(current.size()); ++j) {
    const Eigen::Vector2d p = FeaturePoint(current[j]);
    const Eigen::Vector2d q(c * p.x() - s * p.y() + cam.x, s * p.x() + c * p.y() + cam.y);
    const double pose_term = gate.pose_sigmas * std::sqrt(gate.pos_var + p.squaredNorm() * gate.theta_var);
    for (int i = 0; i < static_cast<int>(reference.size()); ++i) {
      if (reference[i].descriptor_id != current[j].descriptor_id) continue;
      const double d = (FeaturePoint(reference[i]) - q).norm();
      const double limit =
          gate.base_m + gate.noise_sigmas * (noise.Sigma(reference[i]) + noise.Sigma(current[j])) + pose_term;
      if (d <= limit) candidates.push_back({d, i, j});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) { return x.d < y.d; });
  std::vector<bool> used_ref(reference.size(), false), used_cur(current.size(), false);
  std::vector<PointPair> pairs;
  for (const auto& m : candidates) {
    if (used_ref[m.ref] || used_cur[m.cur]) continue;
    used_ref[m.ref] = used_cur[m.cur] = true;
    const Feature& fa = reference[m.ref];
    const Feature& fb = current[m.cur];
    PointPair pair{FeaturePoint(fa), FeaturePoint(fb), std::hypot(noise.Sigma(fa), noise.Sigma(fb))};
    if (noise.full_covariance) {
      pair.has_covariance = true;
      pair.cov_a = noise.Covariance(fa);
      pair.cov_b = noise.Covariance(fb);
    }
    pairs.push_back(pair);
  }
  FrameAlignment out;
  out.alignment = AlignRansac(pairs, ransac);
  out.ok = out.alignment.ok;
  if (!out.ok) return out;
  // In the base frames, with the covariance through the numeric Jacobian of T_b = M T_c M^-1.
  auto to_base = [&](const Eigen::Vector3d& v) {
    const Pose2 t = mount * Pose2{v.x(), v.y(), v.z()} * mount.Inverse();
    return Eigen::Vector3d(t.x, t.y, t.theta);
  };
  const AlignmentResult& a = out.alignment;
  const Eigen::Vector3d v0(a.T_a_b.x, a.T_a_b.y, a.T_a_b.theta);
  const Eigen::Vector3d zb = to_base(v0);
  Eigen::Matrix3d J;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d h = Eigen::Vector3d::Zero();
    h(k) = 1e-6;
    Eigen::Vector3d d = to_base(v0 + h) - to_base(v0 - h);
    d(2) = WrapAngle(d(2));
    J.col(k) = d / 2e-6;
  }
  out.T_base = Pose2{zb.x(), zb.y(), WrapAngle(zb.z())};
  out.covariance = J * a.covariance * J.transpose();
  return out;
}

}  // namespace ralc::vio
