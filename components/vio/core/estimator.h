#pragma once

// Visual-inertial-wheel odometry for a differential-drive robot: an EKF over the pose in the odom frame,
// the gyro's z bias and its scale factor error, with two stochastic clones (the pose at the last camera frame and at
// the last keyframe) so that relative measurements and relative covariances are exact within the filter.
//
//   propagation (each wheel sample): translation from the wheels' mean travel, rotation from the gyro
//     (minus the bias, divided by 1 + the scale error) integrated over the interval; wheel slip as noise relative to
//     each wheel's travel, gyro white noise and bias random walk. At rest (no encoder tick) the heading is held and the
//     gyro's mean reading is a direct measurement of its bias (zero-velocity update).
//   correction (each camera frame): features matched to the last keyframe's (or, when that fails, to the
//     previous frame's) by descriptor, gated around the predicted motion; a RANSAC 2D rigid alignment of
//     the matched points gives the camera's motion with its covariance, expressed in the base frame, as a
//     measurement of the pose relative to that clone (Mahalanobis-gated). Measuring against the keyframe
//     keeps the frame-to-frame errors from accumulating between keyframes; successive frames share the
//     keyframe's feature noise, which the filter treats as independent (an approximation).
//   depth rows (optional, scan_matching): where VO has no update, the frame's depth row (taken at the same
//     instant) aligned to the keyframe's by point-to-line ICP; the alignment's heading updates the heading
//     relative to the keyframe clone (scan_matching.h, docs/slam.md).
//   keyframes (at camera frames): when the pose has moved keyframe_distance_m or turned
//     keyframe_angle_rad since the last keyframe; each carries its motion since the previous keyframe with
//     the filter's covariance of that relative pose, and the frame's features.
//
// Inputs must come in time order per stream; a feature frame is applied once the wheels have reached its
// stamp (the interval is split there). Pure C++: the vio node feeds it from DDS, tests from the simulator.

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "components/common/core/clock.h"
#include "components/common/core/config.h"
#include "components/pose_graph/core/se2.h"
#include "components/vio/core/feature_matching.h"
#include "components/vio/core/scan_matching.h"

namespace ralc::vio {

using common::TimeNs;

struct WheelSample {
  TimeNs stamp_ns = 0;
  std::int64_t left_ticks = 0;
  std::int64_t right_ticks = 0;
  std::uint32_t ticks_per_revolution = 0;
};

struct GyroSample {
  TimeNs stamp_ns = 0;
  double wz = 0;  // rad/s about the base's z axis
};

struct FeatureFrame {
  TimeNs stamp_ns = 0;
  std::vector<Feature> features;
  // The depth camera's row taken at the same instant (an RGB-D camera's), as points in the base frame
  // (ScanPoints); empty when there is none.
  std::vector<ScanPoint> scan;
};

struct VioOptions {
  // The first keyframe's id (a resumed run goes on after the checkpoint's ids: ralc explore --resume).
  std::int64_t first_keyframe_id = 0;
  double wheel_radius_m = 0.035;
  double wheel_base_m = 0.23;
  double slip_sigma = 0.02;                // relative sigma of each wheel's travel over an interval
  double wheel_sigma_floor_m = 1e-4;       // absolute floor of that sigma while moving
  double gyro_noise_density = 0.004;       // rad/s/sqrt(Hz)
  double gyro_bias_random_walk = 0.00004;  // rad/s^2/sqrt(Hz)
  double gyro_initial_bias_sigma = 0.005;  // rad/s
  // Prior sigma of the gyro's scale factor error e (it reads (1 + e) times the rate), estimated online
  // against visual odometry; 0: not estimated (e = 0), the default for now: it takes 10-35% off the
  // odometry's drift in explorations, but the maps were not better on seven R-ALC runs (docs/slam.md,
  // "The gyro's scale factor"); 0.02 (a MEMS gyro's 2%) to use it.
  double gyro_scale_sigma = 0;
  std::vector<double> camera_mount{0.1, 0.0, 0.0};  // x, y, yaw of the feature camera in the base frame
  double range_sigma_base_m = 0.01;                 // feature range noise: base + prop * range + quad * range^2
  double range_sigma_prop = 0.02;
  double range_sigma_quad_per_m = 0.004;  // + quad * range^2
  double bearing_sigma_rad = 0.005;
  double match_gate_m = 0.2;  // association gate around the predicted position (plus 3 sigma)
  int ransac_iterations = 100;
  double inlier_sigmas = 3.0;
  int min_inliers = 6;
  double vo_covariance_scale = 1.0;  // on the alignment's covariance (1: as computed from the feature noise)
  double vo_gate_chi2 = 16.27;       // Mahalanobis gate of a VO update (chi2, 3 dof, 99.9%)
  double keyframe_distance_m = 0.3;
  double keyframe_angle_rad = 0.35;
  // Depth scan matching (experimental, off by default): where VO has no update for a frame, the frame's
  // depth row is aligned to the keyframe's by point-to-line ICP (scan_matching.h) and its heading is a
  // measurement of the heading relative to the keyframe clone (gated, 1 dof; the translation is not used,
  // see docs/slam.md). Without features it holds the heading 10x better than the gyro; in explorations
  // its effect was lost in the spread of single runs (docs/slam.md has the numbers).
  bool scan_matching = false;
  std::vector<double> depth_mount{0.12, 0.0, 0.0};  // x, y, yaw of the depth camera in the base frame
  double depth_sigma_base_m = 0.002;                // its range noise: base + quad * range^2
  double depth_sigma_quad_per_m = 0.0025;
  // On the ICP heading variance: successive frames are matched against one keyframe scan, whose noise
  // they share, and the line model is approximate; the filter takes each update as independent.
  double scan_covariance_scale = 1.0;

  static const common::config::Schema<VioOptions>& Schema();
};

struct OdometryEstimate {
  TimeNs stamp_ns = 0;
  pose_graph::Pose2 pose;  // T_odom_base
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double v_m_s = 0;
  double w_rad_s = 0;
  double gyro_bias = 0;
  double gyro_bias_sigma = 0;
  double gyro_scale = 0;  // the scale factor error learnt so far (VioOptions::gyro_scale_sigma)
  double gyro_scale_sigma = 0;
};

// The encoders' counts at a moment (between two samples: interpolated), for a restart's reference.
struct WheelTicksAt {
  TimeNs stamp_ns = 0;
  double left_ticks = 0;
  double right_ticks = 0;
  std::uint32_t ticks_per_revolution = 0;
};

struct KeyframeData {
  std::uint64_t id = 0;
  TimeNs stamp_ns = 0;
  pose_graph::Pose2 T_odom_base;
  bool has_edge = false;                                 // false for the first keyframe
  std::uint64_t from_id = 0;                             // the previous keyframe (with has_edge)
  pose_graph::Pose2 delta;                               // this keyframe in the frame of the previous one
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  // of delta, over (x, y, theta)
  std::vector<Feature> features;
  std::optional<WheelTicksAt> wheels;  // the encoders at the keyframe's stamp (nullopt before the first sample)
  double gyro_bias = 0, gyro_bias_sigma = 0;
  double gyro_scale = 0, gyro_scale_sigma = 0;
};

struct VioStats {
  std::uint64_t wheel_samples = 0;
  std::uint64_t frames = 0;
  std::uint64_t vo_updates = 0;
  std::uint64_t vo_keyframe_updates = 0;  // of which against the keyframe (the rest: the previous frame)
  std::uint64_t vo_too_few_matches = 0;
  std::uint64_t vo_gated = 0;  // alignment found but inconsistent with the prediction
  std::uint64_t scan_updates = 0;
  std::uint64_t scan_failed = 0;  // too few returns or pairs, or a poor fit
  std::uint64_t scan_gated = 0;
  std::uint64_t zero_velocity_updates = 0;
  std::uint64_t intervals_without_gyro = 0;  // heading from the wheels instead
  std::uint64_t stale_inputs = 0;            // samples older than what was already processed
  std::uint64_t keyframes = 0;
};

class VioEstimator {
 public:
  explicit VioEstimator(const VioOptions& options);

  void AddGyro(const GyroSample& sample);
  void AddFeatures(FeatureFrame frame);
  // Propagates to the sample's stamp, applying the feature frames due by then; nullopt for the first
  // sample (it only sets the encoders' reference) and for stale ones.
  std::optional<OdometryEstimate> AddWheels(const WheelSample& sample);

  // Goes on from an earlier run's keyframe `previous_id` at `T_odom_base` (a restarted vio, with the
  // pose graph's newest keyframe; docs/faults.md): the odometry continues in that odom frame, and the
  // first keyframe is chained to `previous_id`, its edge's covariance widened by `unknown` (the motion
  // between that keyframe and the restart, which nobody measured). Before any sample.
  void Resume(const pose_graph::Pose2& T_odom_base, std::uint64_t previous_id, const Eigen::Matrix3d& unknown);
  // The same from the vio's own last keyframe, with what the earlier run knew at it (its state file): the
  // encoders' counts there — the first wheel sample then brings the motion since, integrated as one
  // interval with the heading from the wheels (the gyro's readings of that time are gone) — and the
  // gyro bias and scale factor error learnt so far (gyro_scale_sigma <= 0: not known, the prior's).
  void Resume(const pose_graph::Pose2& T_odom_base, std::uint64_t previous_id, const Eigen::Matrix3d& unknown,
              const WheelTicksAt& wheels, double gyro_bias, double gyro_bias_sigma, double gyro_scale = 0,
              double gyro_scale_sigma = 0);

  std::vector<KeyframeData> TakeKeyframes();
  OdometryEstimate Current() const;
  const VioStats& stats() const { return stats_; }

 private:
  static constexpr int kP = 0, kB = 3, kC = 4, kK = 7, kS = 10, kN = 11;
  using StateCov = Eigen::Matrix<double, kN, kN>;

  void Propagate(TimeNs t, double dl, double dr);
  double IntegrateGyro(TimeNs t0, TimeNs t1, bool* have);
  void ApplyFrame(const FeatureFrame& frame);
  enum class VoResult { kUpdated, kTooFewMatches, kGated, kNoReference };
  // Visual odometry of `frame` against `reference`, whose pose is the clone at `clone`; updates on success.
  VoResult MeasureAgainst(int clone, const FeatureFrame& reference, const FeatureFrame& frame);
  // Depth scan matching of `frame` against the keyframe's scan; updates on success.
  void ApplyScan(const FeatureFrame& frame);
  // The EKF update with innovation y (D measured dimensions, Jacobian H over the state, noise R), Joseph
  // form; false when the Mahalanobis distance of y exceeds gate_chi2 (then nothing changes).
  template <int D>
  bool GatedUpdate(const Eigen::Matrix<double, D, 1>& y, const Eigen::Matrix<double, D, kN>& H,
                   const Eigen::Matrix<double, D, D>& R, double gate_chi2);
  void CloneInto(int index);  // state and covariance of the current pose into the clone at `index`
  // After keyframe `kf` (cloned into kK): the pose block restarts, exactly known relative to it (see the .cc).
  void RestartAtKeyframe(const KeyframeData& kf);
  pose_graph::Pose2 StatePose(int index) const;
  void SetStatePose(int index, const pose_graph::Pose2& p);
  // Between(clone, current) and its Jacobian with respect to the full state.
  pose_graph::Pose2 RelativeToClone(int clone, Eigen::Matrix<double, 3, kN>* H) const;

  VioOptions options_;
  Eigen::Matrix<double, kN, 1> x_ = Eigen::Matrix<double, kN, 1>::Zero();
  StateCov P_ = StateCov::Zero();
  VioStats stats_;

  bool have_wheels_ = false;
  WheelSample last_wheels_;
  std::optional<WheelTicksAt> wheels_at_frame_;  // the encoders at the frame being applied
  std::optional<WheelTicksAt> resume_wheels_;    // a Resume's reference, for the next wheel sample
  bool wheels_only_next_ = false;                // that interval's heading from the wheels
  TimeNs now_ns_ = 0;
  double last_v_ = 0, last_w_ = 0;

  std::deque<GyroSample> gyro_;
  bool have_rate_ = false;
  double rate_ = 0;  // the latest gyro reading at or before now_ns_

  std::deque<FeatureFrame> pending_frames_;
  bool have_prev_frame_ = false;
  FeatureFrame prev_frame_;
  FeatureFrame keyframe_frame_;
  std::vector<ScanPoint> keyframe_scan_;

  bool have_keyframe_ = false;
  pose_graph::Pose2 keyframe_abs_pose_;                         // the last keyframe in the odom frame
  Eigen::Matrix3d keyframe_abs_cov_ = Eigen::Matrix3d::Zero();  // its accumulated uncertainty
  std::uint64_t next_keyframe_id_ = 0;
  std::uint64_t previous_keyframe_id_ = 0;                       // the edge's other end of the next keyframe
  Eigen::Matrix3d resume_covariance_ = Eigen::Matrix3d::Zero();  // added to the first edge after Resume
  std::vector<KeyframeData> keyframes_;
};

}  // namespace ralc::vio
