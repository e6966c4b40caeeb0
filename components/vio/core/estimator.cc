#include "components/vio/core/estimator.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ralc::vio {

using common::config::Range;
using pose_graph::Between;
using pose_graph::Pose2;
using pose_graph::WrapAngle;

const common::config::Schema<VioOptions>& VioOptions::Schema() {
  static const auto schema =
      common::config::Schema<VioOptions>()
          .Field("first_keyframe_id", &VioOptions::first_keyframe_id,
                 "the first keyframe's id (ralc explore --resume continues after the checkpoint's)",
                 Range<std::int64_t>{0, std::int64_t{1} << 53})
          .Field("wheel_radius_m", &VioOptions::wheel_radius_m, "nominal wheel radius", Range<double>{0.005, 1.0})
          .Field("wheel_base_m", &VioOptions::wheel_base_m, "distance between the wheels", Range<double>{0.02, 5.0})
          .Field("slip_sigma", &VioOptions::slip_sigma, "relative sigma of a wheel's travel per interval",
                 Range<double>{0.0, 1.0})
          .Field("wheel_sigma_floor_m", &VioOptions::wheel_sigma_floor_m, "absolute floor of that sigma",
                 Range<double>{0.0, 0.1})
          .Field("gyro_noise_density", &VioOptions::gyro_noise_density, "gyro white noise, rad/s/sqrt(Hz)",
                 Range<double>{1e-6, 1.0})
          .Field("gyro_bias_random_walk", &VioOptions::gyro_bias_random_walk, "gyro bias walk, rad/s^2/sqrt(Hz)",
                 Range<double>{0.0, 1.0})
          .Field("gyro_initial_bias_sigma", &VioOptions::gyro_initial_bias_sigma, "prior sigma of the bias, rad/s",
                 Range<double>{1e-6, 1.0})
          .Field("gyro_scale_sigma", &VioOptions::gyro_scale_sigma,
                 "prior sigma of the gyro's scale factor error, estimated online (0: not estimated)",
                 Range<double>{0.0, 0.5})
          .Field("camera_mount", &VioOptions::camera_mount, "feature camera in the base frame: [x, y, yaw]")
          .Field("range_sigma_base_m", &VioOptions::range_sigma_base_m, "feature range sigma at 0 m",
                 Range<double>{1e-4, 1.0})
          .Field("range_sigma_prop", &VioOptions::range_sigma_prop, "feature range sigma per metre",
                 Range<double>{0.0, 1.0})
          .Field("range_sigma_quad_per_m", &VioOptions::range_sigma_quad_per_m, "feature range sigma per m^2",
                 Range<double>{0.0, 1.0})
          .Field("bearing_sigma_rad", &VioOptions::bearing_sigma_rad, "feature bearing sigma", Range<double>{0.0, 0.5})
          .Field("match_gate_m", &VioOptions::match_gate_m, "association gate around the prediction",
                 Range<double>{0.01, 5.0})
          .Field("ransac_iterations", &VioOptions::ransac_iterations, "RANSAC hypotheses per frame",
                 Range<int>{1, 100000})
          .Field("inlier_sigmas", &VioOptions::inlier_sigmas, "inlier threshold in sigmas", Range<double>{0.5, 20.0})
          .Field("min_inliers", &VioOptions::min_inliers, "inliers needed for a VO update", Range<int>{2, 1000})
          .Field("vo_covariance_scale", &VioOptions::vo_covariance_scale, "inflation of the VO covariance",
                 Range<double>{0.1, 1000.0})
          .Field("vo_gate_chi2", &VioOptions::vo_gate_chi2, "Mahalanobis gate of a VO update", Range<double>{0.1, 1e6})
          .Field("keyframe_distance_m", &VioOptions::keyframe_distance_m, "travel that makes a keyframe",
                 Range<double>{0.01, 100.0})
          .Field("keyframe_angle_rad", &VioOptions::keyframe_angle_rad, "rotation that makes a keyframe",
                 Range<double>{0.01, 6.3})
          .Field("scan_matching", &VioOptions::scan_matching,
                 "align each frame's depth row to the keyframe's (point-to-line ICP) as a second measurement")
          .Field("depth_mount", &VioOptions::depth_mount, "depth camera in the base frame: [x, y, yaw]")
          .Field("depth_sigma_base_m", &VioOptions::depth_sigma_base_m, "depth range sigma at 0 m",
                 Range<double>{1e-5, 1.0})
          .Field("depth_sigma_quad_per_m", &VioOptions::depth_sigma_quad_per_m, "depth range sigma per m^2",
                 Range<double>{0.0, 1.0})
          .Field("scan_covariance_scale", &VioOptions::scan_covariance_scale, "inflation of the ICP covariance",
                 Range<double>{0.1, 1000.0})
          .Check([](const VioOptions& o) -> std::optional<common::config::Violation> {
            if (o.camera_mount.size() != 3) return common::config::Violation{"camera_mount", "expected [x, y, yaw]"};
            if (o.depth_mount.size() != 3) return common::config::Violation{"depth_mount", "expected [x, y, yaw]"};
            return std::nullopt;
          });
  return schema;
}

namespace {

constexpr double kHeadingGateChi2 = 10.83;  // 1 dof, 99.9%

Pose2 MountPose(const std::vector<double>& m) { return Pose2{m[0], m[1], m[2]}; }

// d Between(c, p) / d (c, p) as 3x3 blocks, with (x, y, theta) additive parameters.
void BetweenJacobians(const Pose2& c, const Pose2& p, Eigen::Matrix3d* Jc, Eigen::Matrix3d* Jp) {
  const double co = std::cos(c.theta), si = std::sin(c.theta);
  const double dx = p.x - c.x, dy = p.y - c.y;
  *Jp << co, si, 0,  //
      -si, co, 0,    //
      0, 0, 1;
  *Jc << -co, -si, -si * dx + co * dy,  //
      si, -co, -co * dx - si * dy,      //
      0, 0, -1;
}

// The covariance of a * delta (first order) from those of a (heading theta_a) and of delta, independent.
Eigen::Matrix3d ComposedCovariance(double theta_a, const Eigen::Matrix3d& cov_a, const Pose2& delta,
                                   const Eigen::Matrix3d& cov_delta) {
  const double c = std::cos(theta_a), s = std::sin(theta_a);
  Eigen::Matrix3d Ja = Eigen::Matrix3d::Identity();
  Ja(0, 2) = -s * delta.x - c * delta.y;
  Ja(1, 2) = c * delta.x - s * delta.y;
  Eigen::Matrix3d Jd = Eigen::Matrix3d::Identity();
  Jd.block<2, 2>(0, 0) << c, -s, s, c;
  return Ja * cov_a * Ja.transpose() + Jd * cov_delta * Jd.transpose();
}

}  // namespace

VioEstimator::VioEstimator(const VioOptions& options)
    : options_(options), next_keyframe_id_(static_cast<std::uint64_t>(options.first_keyframe_id)) {
  P_.diagonal().setConstant(1e-12);
  P_(kB, kB) = options_.gyro_initial_bias_sigma * options_.gyro_initial_bias_sigma;
  P_(kS, kS) = options_.gyro_scale_sigma * options_.gyro_scale_sigma;
}

Pose2 VioEstimator::StatePose(int i) const { return Pose2{x_(i), x_(i + 1), x_(i + 2)}; }

void VioEstimator::SetStatePose(int i, const Pose2& p) {
  x_(i) = p.x;
  x_(i + 1) = p.y;
  x_(i + 2) = WrapAngle(p.theta);
}

void VioEstimator::CloneInto(int index) {
  x_.segment<3>(index) = x_.segment<3>(kP);
  P_.block<3, kN>(index, 0) = P_.block<3, kN>(kP, 0);
  P_.block<kN, 3>(0, index) = P_.block<kN, 3>(0, kP);
  P_.block<3, 3>(index, index) = P_.block<3, 3>(kP, kP);
}

Pose2 VioEstimator::RelativeToClone(int clone, Eigen::Matrix<double, 3, kN>* H) const {
  const Pose2 c = StatePose(clone), p = StatePose(kP);
  Eigen::Matrix3d Jc, Jp;
  BetweenJacobians(c, p, &Jc, &Jp);
  H->setZero();
  H->block<3, 3>(0, clone) = Jc;
  H->block<3, 3>(0, kP) = Jp;
  return Between(c, p);
}

void VioEstimator::AddGyro(const GyroSample& sample) {
  if (sample.stamp_ns <= now_ns_ && have_wheels_) {
    ++stats_.stale_inputs;  // the interval it belongs to is integrated already
    rate_ = sample.wz;
    have_rate_ = true;
    return;
  }
  if (!gyro_.empty() && sample.stamp_ns < gyro_.back().stamp_ns) {
    ++stats_.stale_inputs;
    return;
  }
  gyro_.push_back(sample);
}

void VioEstimator::AddFeatures(FeatureFrame frame) {
  if ((have_wheels_ && frame.stamp_ns < now_ns_) ||
      (!pending_frames_.empty() && frame.stamp_ns < pending_frames_.back().stamp_ns)) {
    ++stats_.stale_inputs;
    return;
  }
  pending_frames_.push_back(std::move(frame));
}

double VioEstimator::IntegrateGyro(TimeNs t0, TimeNs t1, bool* have) {
  // Each reading is the rate over the interval since the previous reading (a rate gyro's output averaged
  // over its sample period; the simulator's exactly): backward hold. The part of [t0, t1] after the last
  // reading takes the next reading's rate when that has arrived, else the latest one's. (A forward hold
  // lagged the integrated heading by one gyro period: 8 mrad while turning at 0.8 rad/s, which visual
  // odometry measured and the filter took for bias.)
  double integral = 0;
  TimeNs cur = t0;
  while (!gyro_.empty() && gyro_.front().stamp_ns <= t1) {
    const GyroSample s = gyro_.front();
    gyro_.pop_front();
    if (s.stamp_ns > cur) integral += s.wz * 1e-9 * static_cast<double>(s.stamp_ns - cur);
    cur = std::max(cur, s.stamp_ns);
    rate_ = s.wz;
    have_rate_ = true;
  }
  if (t1 > cur) {
    if (!gyro_.empty()) {
      integral += gyro_.front().wz * 1e-9 * static_cast<double>(t1 - cur);
    } else if (have_rate_) {
      integral += rate_ * 1e-9 * static_cast<double>(t1 - cur);
    }
  }
  *have = have_rate_ || !gyro_.empty();
  return integral;
}

void VioEstimator::Propagate(TimeNs t, double dl, double dr) {
  const double dt = 1e-9 * static_cast<double>(t - now_ns_);
  if (dt <= 0) return;
  bool have_gyro = false;
  const double gint = IntegrateGyro(now_ns_, t, &have_gyro);
  now_ns_ = t;
  const double ds = 0.5 * (dl + dr);
  const bool at_rest = dl == 0.0 && dr == 0.0;
  const double b = x_(kB);
  // The gyro reads (1 + e) times the rate plus the bias: the rate is (reading - bias) / (1 + e).
  const double q = 1.0 / (1.0 + x_(kS));
  double dtheta;
  // d dtheta / d (dl, dr, gint)
  Eigen::RowVector3d dth_du;
  const bool gyro_heading = !at_rest && have_gyro && !wheels_only_next_;
  if (at_rest) {
    dtheta = 0;  // a differential drive cannot turn without its wheels
    dth_du.setZero();
  } else if (gyro_heading) {
    dtheta = (gint - b * dt) * q;
    dth_du << 0, 0, q;
  } else {
    if (!wheels_only_next_) ++stats_.intervals_without_gyro;
    dtheta = (dr - dl) / options_.wheel_base_m;
    dth_du << -1.0 / options_.wheel_base_m, 1.0 / options_.wheel_base_m, 0;
  }
  const double th = x_(kP + 2);
  const double thm = th + 0.5 * dtheta;
  const double cm = std::cos(thm), sm = std::sin(thm);
  x_(kP) += ds * cm;
  x_(kP + 1) += ds * sm;
  x_(kP + 2) = WrapAngle(th + dtheta);
  last_v_ = ds / dt;
  last_w_ = dtheta / dt;

  // Jacobians: F over the state, G over the inputs (dl, dr, gint).
  StateCov F = StateCov::Identity();
  const double ddth_db = gyro_heading ? -dt * q : 0.0;
  const double ddth_ds = gyro_heading ? -dtheta * q : 0.0;
  wheels_only_next_ = false;
  F(kP, kP + 2) = -ds * sm;
  F(kP + 1, kP + 2) = ds * cm;
  F(kP, kB) = -ds * sm * 0.5 * ddth_db;
  F(kP + 1, kB) = ds * cm * 0.5 * ddth_db;
  F(kP + 2, kB) = ddth_db;
  F(kP, kS) = -ds * sm * 0.5 * ddth_ds;
  F(kP + 1, kS) = ds * cm * 0.5 * ddth_ds;
  F(kP + 2, kS) = ddth_ds;
  Eigen::Matrix<double, 3, 3> G;
  for (int k = 0; k < 3; ++k) {
    const double dds = k < 2 ? 0.5 : 0.0;
    G(0, k) = dds * cm - ds * sm * 0.5 * dth_du(k);
    G(1, k) = dds * sm + ds * cm * 0.5 * dth_du(k);
    G(2, k) = dth_du(k);
  }
  Eigen::Matrix3d Q = Eigen::Matrix3d::Zero();
  if (!at_rest) {
    const double sl = options_.slip_sigma * std::abs(dl) + options_.wheel_sigma_floor_m;
    const double sr = options_.slip_sigma * std::abs(dr) + options_.wheel_sigma_floor_m;
    Q(0, 0) = sl * sl;
    Q(1, 1) = sr * sr;
    Q(2, 2) = options_.gyro_noise_density * options_.gyro_noise_density * dt;
  }
  P_ = F * P_ * F.transpose();
  P_.block<3, 3>(kP, kP) += G * Q * G.transpose();
  P_(kB, kB) += options_.gyro_bias_random_walk * options_.gyro_bias_random_walk * dt;

  // At rest the gyro's mean reading is its bias.
  if (at_rest && have_gyro) {
    const double z = gint / dt;
    const double r = options_.gyro_noise_density * options_.gyro_noise_density / dt;
    const double s = P_(kB, kB) + r;
    const Eigen::Matrix<double, kN, 1> K = P_.col(kB) / s;
    x_ += K * (z - b);
    x_(kP + 2) = WrapAngle(x_(kP + 2));
    StateCov IKH = StateCov::Identity();
    IKH.col(kB) -= K;
    P_ = IKH * P_ * IKH.transpose() + K * r * K.transpose();
    ++stats_.zero_velocity_updates;
  }
  P_ = 0.5 * (P_ + P_.transpose());
}

std::optional<OdometryEstimate> VioEstimator::AddWheels(const WheelSample& sample) {
  if (!have_wheels_) {
    have_wheels_ = true;
    last_wheels_ = sample;
    now_ns_ = sample.stamp_ns;
    // Readings before the first wheel sample only set the gyro's current rate.
    bool have = false;
    IntegrateGyro(now_ns_, now_ns_, &have);
    while (!pending_frames_.empty() && pending_frames_.front().stamp_ns <= now_ns_) {
      wheels_at_frame_ = WheelTicksAt{pending_frames_.front().stamp_ns, static_cast<double>(sample.left_ticks),
                                      static_cast<double>(sample.right_ticks), sample.ticks_per_revolution};
      ApplyFrame(pending_frames_.front());
      pending_frames_.pop_front();
    }
    return std::nullopt;
  }
  if (sample.stamp_ns <= last_wheels_.stamp_ns || sample.ticks_per_revolution == 0) {
    ++stats_.stale_inputs;
    return std::nullopt;
  }
  ++stats_.wheel_samples;
  const double per_tick = 2.0 * M_PI * options_.wheel_radius_m / sample.ticks_per_revolution;
  // From a Resume's reference (fractional counts) or the previous sample.
  const double left0 = resume_wheels_ ? resume_wheels_->left_ticks : static_cast<double>(last_wheels_.left_ticks);
  const double right0 = resume_wheels_ ? resume_wheels_->right_ticks : static_cast<double>(last_wheels_.right_ticks);
  if (resume_wheels_) wheels_only_next_ = true;
  resume_wheels_.reset();
  double dl = per_tick * (static_cast<double>(sample.left_ticks) - left0);
  double dr = per_tick * (static_cast<double>(sample.right_ticks) - right0);
  const TimeNs t0 = last_wheels_.stamp_ns, t1 = sample.stamp_ns;
  // Frames inside the interval: propagate to each (the wheels' travel split in proportion), apply it.
  double done = 0;  // fraction of the interval propagated
  while (!pending_frames_.empty() && pending_frames_.front().stamp_ns <= t1) {
    const FeatureFrame frame = std::move(pending_frames_.front());
    pending_frames_.pop_front();
    const double f = static_cast<double>(frame.stamp_ns - t0) / static_cast<double>(t1 - t0);
    const double step = std::max(0.0, f - done);
    if (step > 0) Propagate(frame.stamp_ns, dl * step, dr * step);
    done = std::max(done, f);
    const double g = std::clamp(f, 0.0, 1.0);
    wheels_at_frame_ =
        WheelTicksAt{frame.stamp_ns, left0 + g * (static_cast<double>(sample.left_ticks) - left0),
                     right0 + g * (static_cast<double>(sample.right_ticks) - right0), sample.ticks_per_revolution};
    ApplyFrame(frame);
  }
  if (done < 1.0) Propagate(t1, dl * (1.0 - done), dr * (1.0 - done));
  last_wheels_ = sample;
  return Current();
}

VioEstimator::VoResult VioEstimator::MeasureAgainst(int clone, const FeatureFrame& reference,
                                                    const FeatureFrame& frame) {
  Eigen::Matrix<double, 3, kN> H;
  const Pose2 predicted = RelativeToClone(clone, &H);  // base motion since the reference frame
  const FeatureNoise noise{options_.range_sigma_base_m, options_.range_sigma_prop, options_.range_sigma_quad_per_m,
                           options_.bearing_sigma_rad, /*full_covariance=*/true};
  MatchGate gate;
  gate.base_m = options_.match_gate_m;
  gate.noise_sigmas = 3.0;
  AlignmentOptions ao;
  ao.iterations = options_.ransac_iterations;
  ao.inlier_sigmas = options_.inlier_sigmas;
  ao.min_inliers = options_.min_inliers;
  ao.seed = static_cast<std::uint64_t>(frame.stamp_ns);
  const FrameAlignment fa =
      MatchAndAlign(reference.features, frame.features, predicted, MountPose(options_.camera_mount), noise, gate, ao);
  if (!fa.ok) return VoResult::kTooFewMatches;
  const Eigen::Matrix3d R = options_.vo_covariance_scale * fa.covariance;
  const Eigen::Vector3d y(fa.T_base.x - predicted.x, fa.T_base.y - predicted.y,
                          WrapAngle(fa.T_base.theta - predicted.theta));
  return GatedUpdate<3>(y, H, R, options_.vo_gate_chi2) ? VoResult::kUpdated : VoResult::kGated;
}

template <int D>
bool VioEstimator::GatedUpdate(const Eigen::Matrix<double, D, 1>& y, const Eigen::Matrix<double, D, kN>& H,
                               const Eigen::Matrix<double, D, D>& R, double gate_chi2) {
  using MatD = Eigen::Matrix<double, D, D>;
  const MatD S = H * P_ * H.transpose() + R;
  const Eigen::LDLT<MatD> ldlt(S);
  const double m2 = y.dot(ldlt.solve(y));
  if (!(m2 <= gate_chi2)) return false;
  const Eigen::Matrix<double, kN, D> K = P_ * H.transpose() * ldlt.solve(MatD::Identity());
  x_ += K * y;
  for (const int i : {kP, kC, kK}) x_(i + 2) = WrapAngle(x_(i + 2));
  const StateCov IKH = StateCov::Identity() - K * H;
  P_ = IKH * P_ * IKH.transpose() + K * R * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose());
  return true;
}

void VioEstimator::ApplyScan(const FeatureFrame& frame) {
  Eigen::Matrix<double, 3, kN> H;
  const Pose2 predicted = RelativeToClone(kK, &H);
  ScanMatchOptions so;
  so.mount = MountPose(options_.depth_mount);
  const ScanAlignment a = AlignScans(keyframe_scan_, frame.scan, predicted, so);
  if (!a.ok) {
    ++stats_.scan_failed;
    return;
  }
  // The heading only: a row constrains it well wherever a wall is in view, while along a wall or a
  // corridor the translation is constrained only by the normals' noise (scan_matching.cc), which as
  // information made the odometry overconfident there (Explore-Bench corridor mIoU 0.88 -> 0.71 with the
  // full 3-dof update).
  const Eigen::Matrix<double, 1, 1> y(WrapAngle(a.T.theta - predicted.theta));
  const Eigen::Matrix<double, 1, 1> r(options_.scan_covariance_scale * a.covariance(2, 2));
  if (!GatedUpdate<1>(y, H.row(2), r, kHeadingGateChi2)) {
    ++stats_.scan_gated;
    return;
  }
  ++stats_.scan_updates;
}

void VioEstimator::ApplyFrame(const FeatureFrame& frame) {
  ++stats_.frames;
  // Against the keyframe first (a long baseline: its error does not accumulate frame by frame), else
  // against the previous frame.
  VoResult r = VoResult::kNoReference;
  if (have_keyframe_) {
    r = MeasureAgainst(kK, keyframe_frame_, frame);
    if (r == VoResult::kUpdated) ++stats_.vo_keyframe_updates;
  }
  if (r != VoResult::kUpdated && have_prev_frame_) r = MeasureAgainst(kC, prev_frame_, frame);
  switch (r) {
    case VoResult::kUpdated: ++stats_.vo_updates; break;
    case VoResult::kTooFewMatches: ++stats_.vo_too_few_matches; break;
    case VoResult::kGated: ++stats_.vo_gated; break;
    case VoResult::kNoReference: break;
  }
  // Depth scan matching where VO had nothing (see VioOptions::scan_matching).
  if (options_.scan_matching && r != VoResult::kUpdated && have_keyframe_ && !keyframe_scan_.empty() &&
      !frame.scan.empty()) {
    ApplyScan(frame);
  }
  CloneInto(kC);
  prev_frame_ = frame;
  have_prev_frame_ = true;

  // Keyframes, at camera frames.
  KeyframeData kf;
  if (!have_keyframe_) {
    kf.has_edge = false;
  } else {
    Eigen::Matrix<double, 3, kN> H;
    const Pose2 rel = RelativeToClone(kK, &H);
    if (std::hypot(rel.x, rel.y) < options_.keyframe_distance_m && std::abs(rel.theta) < options_.keyframe_angle_rad) {
      return;
    }
    kf.has_edge = true;
    kf.delta = rel;
    kf.covariance = H * P_ * H.transpose();
    kf.covariance = 0.5 * (kf.covariance + kf.covariance.transpose());
    kf.covariance.diagonal().array() += 1e-12;
    kf.covariance += resume_covariance_;
    resume_covariance_.setZero();
    kf.from_id = previous_keyframe_id_;
  }
  kf.id = next_keyframe_id_++;
  previous_keyframe_id_ = kf.id;
  kf.stamp_ns = frame.stamp_ns;
  kf.T_odom_base = StatePose(kP);
  kf.features = frame.features;
  kf.wheels = wheels_at_frame_;
  kf.gyro_bias = x_(kB);
  kf.gyro_bias_sigma = std::sqrt(std::max(0.0, P_(kB, kB)));
  kf.gyro_scale = x_(kS);
  kf.gyro_scale_sigma = std::sqrt(std::max(0.0, P_(kS, kS)));
  keyframe_frame_ = frame;
  keyframe_scan_ = frame.scan;
  keyframes_.push_back(std::move(kf));
  have_keyframe_ = true;
  ++stats_.keyframes;
  CloneInto(kK);
  RestartAtKeyframe(keyframes_.back());
}

void VioEstimator::RestartAtKeyframe(const KeyframeData& kf) {
  // The absolute uncertainty of the keyframe, for the odometry's reported covariance only.
  if (kf.has_edge) {
    keyframe_abs_cov_ = ComposedCovariance(keyframe_abs_pose_.theta, keyframe_abs_cov_, kf.delta, kf.covariance);
  }
  keyframe_abs_pose_ = StatePose(kK);
  // Every measurement is relative (visual odometry against the clones, the zero-velocity update on the
  // bias), so the pose's absolute uncertainty never informs one. Kept in P it grows without bound and,
  // its correlations linearized at estimates that later updates moved, leaks into relative updates as
  // spurious information on the absolute heading: long explorations showed 0.2-0.3 rad heading jumps from
  // VO updates whose own heading innovation was 0.05 rad. So the pose block restarts at each keyframe,
  // exactly known relative to it (the keyframe formulation of relative-pose filters): the current pose
  // and both clones equal the keyframe with zero covariance, uncorrelated with the gyro's bias and scale
  // error, which keep theirs. Edge covariances and VO gates only ever used the relative part, which this leaves intact.
  const Eigen::Matrix2d gyro = (Eigen::Matrix2d() << P_(kB, kB), P_(kB, kS), P_(kS, kB), P_(kS, kS)).finished();
  P_.setZero();
  P_.diagonal().setConstant(1e-12);
  P_(kB, kB) = gyro(0, 0);
  P_(kB, kS) = gyro(0, 1);
  P_(kS, kB) = gyro(1, 0);
  P_(kS, kS) = options_.gyro_scale_sigma > 0 ? std::max(gyro(1, 1), 1e-12) : 0.0;
  x_.segment<3>(kC) = x_.segment<3>(kP);
}

void VioEstimator::Resume(const Pose2& T_odom_base, std::uint64_t previous_id, const Eigen::Matrix3d& unknown) {
  if (have_wheels_ || have_keyframe_ || stats_.frames > 0) {
    throw std::logic_error("VioEstimator::Resume after the first sample");
  }
  // The earlier run's keyframe stands in as this one's: the pose and both clones at it, exactly known
  // relative to it (as after any keyframe, RestartAtKeyframe), with no feature frame to match against.
  for (const int i : {kP, kC, kK}) SetStatePose(i, T_odom_base);
  keyframe_abs_pose_ = T_odom_base;
  have_keyframe_ = true;
  previous_keyframe_id_ = previous_id;
  resume_covariance_ = 0.5 * (unknown + unknown.transpose());
}

void VioEstimator::Resume(const Pose2& T_odom_base, std::uint64_t previous_id, const Eigen::Matrix3d& unknown,
                          const WheelTicksAt& wheels, double gyro_bias, double gyro_bias_sigma, double gyro_scale,
                          double gyro_scale_sigma) {
  if (wheels.ticks_per_revolution == 0 || !std::isfinite(wheels.left_ticks) || !std::isfinite(wheels.right_ticks) ||
      !std::isfinite(gyro_bias) || !(gyro_bias_sigma > 0) || !(std::abs(gyro_scale) < 0.5) ||
      !std::isfinite(gyro_scale_sigma)) {
    throw std::invalid_argument("VioEstimator::Resume: a malformed encoder reference, gyro bias or scale");
  }
  Resume(T_odom_base, previous_id, unknown);
  have_wheels_ = true;
  last_wheels_ = WheelSample{wheels.stamp_ns, std::llround(wheels.left_ticks), std::llround(wheels.right_ticks),
                             wheels.ticks_per_revolution};
  resume_wheels_ = wheels;
  now_ns_ = wheels.stamp_ns;
  x_(kB) = gyro_bias;
  P_(kB, kB) = gyro_bias_sigma * gyro_bias_sigma;
  if (options_.gyro_scale_sigma > 0 && gyro_scale_sigma > 0) {
    const double sigma = std::min(gyro_scale_sigma, options_.gyro_scale_sigma);  // never wider than the prior
    x_(kS) = gyro_scale;
    P_(kS, kS) = sigma * sigma;
  }
}

std::vector<KeyframeData> VioEstimator::TakeKeyframes() {
  std::vector<KeyframeData> out;
  out.swap(keyframes_);
  return out;
}

OdometryEstimate VioEstimator::Current() const {
  OdometryEstimate o;
  o.stamp_ns = now_ns_;
  o.pose = StatePose(kP);
  if (have_keyframe_) {
    // The keyframe's absolute uncertainty composed with the pose's, relative to it.
    Eigen::Matrix<double, 3, kN> H;
    const Pose2 rel = RelativeToClone(kK, &H);
    const Eigen::Matrix3d rel_cov = H * P_ * H.transpose();
    o.covariance = ComposedCovariance(keyframe_abs_pose_.theta, keyframe_abs_cov_, rel, rel_cov);
  } else {
    o.covariance = P_.block<3, 3>(kP, kP);
  }
  o.v_m_s = last_v_;
  o.w_rad_s = last_w_;
  o.gyro_bias = x_(kB);
  o.gyro_bias_sigma = std::sqrt(P_(kB, kB));
  o.gyro_scale = x_(kS);
  o.gyro_scale_sigma = std::sqrt(std::max(0.0, P_(kS, kS)));
  return o;
}

}  // namespace ralc::vio
