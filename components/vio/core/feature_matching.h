#pragma once

// Matching the features of two camera frames and aligning them, shared by visual odometry (a frame against
// the keyframe or the previous frame) and loop-closure verification (a keyframe against an old one):
// features associated by descriptor where a predicted relative pose puts them, each used once, nearest
// first; a RANSAC 2D rigid alignment of the pairs; the result as the motion of the base frames with its
// covariance (camera motion T_c mapped by T_b = M T_c M^-1, M the camera mount).

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "components/pose_graph/core/se2.h"
#include "components/vio/core/rigid_alignment.h"

namespace ralc::vio {

struct Feature {
  std::uint32_t descriptor_id = 0;
  double bearing_rad = 0;  // in the camera frame
  double range_m = 0;
  double response = 0;
};

// The feature's point in the camera frame.
Eigen::Vector2d FeaturePoint(const Feature& f);

// Position noise of a feature: range sigma base + prop * r + quad * r^2, bearing sigma times r.
struct FeatureNoise {
  double range_base_m = 0.01;
  double range_prop = 0.02;
  double range_quad_per_m = 0.004;
  double bearing_rad = 0.005;
  // Align with each feature's full covariance (precise across its ray, not along it) rather than the
  // isotropic sigma. Visual odometry does (its rotation comes from the bearings: 2-5x less heading drift);
  // loop-closure verification does not (its gates are calibrated on the isotropic fit, and with the full
  // covariances the Explore-Bench loop accepted a closure 0.26 m off along a corridor).
  bool full_covariance = false;
  double RangeSigma(const Feature& f) const;  // base + prop * r + quad * r^2
  double Sigma(const Feature& f) const;       // hypot(range sigma, bearing sigma * r)
  // In the camera frame: the range sigma along the ray, bearing sigma times range across it.
  Eigen::Matrix2d Covariance(const Feature& f) const;
};

// A reference feature is a candidate for a current one when it has the same descriptor and lies within
// base_m + noise_sigmas * (sigma_ref + sigma_cur) + pose_sigmas * sqrt(pos_var + |p_cur|^2 theta_var) of
// where the prediction puts the current one (pos_var, theta_var: the predicted pose's uncertainty).
struct MatchGate {
  double base_m = 0.2;
  double noise_sigmas = 0;
  double pose_sigmas = 0;
  double pos_var = 0;
  double theta_var = 0;
};

struct FrameAlignment {
  bool ok = false;                                           // enough inliers (alignment.ok)
  AlignmentResult alignment;                                 // in the camera frames
  Pose2 T_base;                                              // the current base frame in the reference base frame
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  // of T_base over (x, y, theta)
};

// `predicted_base`: the current base frame in the reference base frame, as predicted.
FrameAlignment MatchAndAlign(const std::vector<Feature>& reference, const std::vector<Feature>& current,
                             const Pose2& predicted_base, const Pose2& mount, const FeatureNoise& noise,
                             const MatchGate& gate, const AlignmentOptions& ransac);

}  // namespace ralc::vio
