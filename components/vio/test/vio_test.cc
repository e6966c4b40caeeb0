#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <map>
#include <random>

#include "components/vio/core/estimator.h"
#include "components/vio/core/input_sequencer.h"
#include "components/vio/core/rigid_alignment.h"
#include "sim_bridge/core/floor_plan.h"
#include "sim_bridge/core/simulator.h"
#include "sim_bridge/core/tour.h"
#include "sim_bridge/test/test_plans.h"

namespace ralc::vio {
namespace {

using pose_graph::Pose2;

// Depth rows of the simulator's camera at two poses in `world`: at a and at a * delta.
std::pair<DepthRow, DepthRow> TwoRows(const sim::FloorPlan& world, const Pose2& a, const Pose2& delta,
                                      std::uint64_t seed = 3) {
  sim::SimWorld w(world, sim::RobotOptions{}, sim::Pose2{a.x, a.y, a.theta});
  sim::DepthCamera depth(sim::DepthOptions{}, seed);
  auto row = [&](const sim::DepthScanData& d) {
    return DepthRow{d.stamp_ns, d.angle_min_rad, d.angle_increment_rad, d.range_min_m, d.range_max_m, d.ranges};
  };
  const DepthRow ra = row(depth.Measure(w, 0));
  const Pose2 b = a * delta;
  EXPECT_TRUE(w.Teleport(sim::Pose2{b.x, b.y, b.theta}));
  return {ra, row(depth.Measure(w, 100'000'000))};
}

// A w x h m room with a 0.5 x 1 m box at x 3-3.5 m, y 1.5-2.5 m, so that a view is not a lone corner.
sim::FloorPlan RoomWithABox(double w, double h) {
  sim::FloorPlan room = sim::testing::MakeRoom(w, h);
  for (int r = 30; r < 50; ++r) {
    for (int c = 60; c < 70; ++c) room.cells[static_cast<std::size_t>(r) * room.width + c] = sim::Cell::kOccupied;
  }
  return room;
}

const sim::DepthOptions kDepth{};
const Pose2 kDepthMount{kDepth.mount[0], kDepth.mount[1], kDepth.mount[2]};
const DepthNoise kDepthNoise{kDepth.noise_base_m, kDepth.noise_quad_per_m};

// Their returns as scan points.
std::pair<std::vector<ScanPoint>, std::vector<ScanPoint>> TwoScans(const sim::FloorPlan& world, const Pose2& a,
                                                                   const Pose2& delta, std::uint64_t seed = 3) {
  const auto [ra, rb] = TwoRows(world, a, delta, seed);
  return {ScanPoints(ra, kDepthMount, kDepthNoise), ScanPoints(rb, kDepthMount, kDepthNoise)};
}

TEST(ScanMatching, RecoversTheMotionBetweenTwoRowsInARoom) {
  const sim::FloorPlan room = RoomWithABox(5, 4);
  const Pose2 delta{0.25, 0.06, 0.12};
  const auto [ref, cur] = TwoScans(room, Pose2{1.5, 1.6, 0.3}, delta);
  ASSERT_GT(ref.size(), 60u);
  ScanMatchOptions o;
  o.mount = Pose2{0.12, 0.0, 0.0};                                           // the simulator's depth camera
  const ScanAlignment a = AlignScans(ref, cur, Pose2{0.30, 0.02, 0.09}, o);  // the prediction 6 cm, 0.03 rad off
  ASSERT_TRUE(a.ok) << a.why;
  EXPECT_NEAR(a.T.x, delta.x, 0.01);
  EXPECT_NEAR(a.T.y, delta.y, 0.01);
  EXPECT_NEAR(a.T.theta, delta.theta, 0.003);
  EXPECT_LT(std::sqrt(a.covariance(2, 2)), 0.01);
  EXPECT_LT(a.rms_m, 0.02);
}

TEST(ScanMatching, AgainstALoneWallOnlyTheHeadingAndTheDistanceToItAreKnown) {
  // Facing a long wall (y = 4 m) head-on from 1.5 m, moving along it: nothing fixes x.
  const sim::FloorPlan hall = sim::testing::MakeRoom(30, 4);
  const auto [ref, cur] = TwoScans(hall, Pose2{15.0, 2.5, M_PI / 2}, Pose2{0.1, 0.0, 0.05});
  ScanMatchOptions o;
  o.mount = Pose2{0.12, 0.0, 0.0};
  const ScanAlignment a = AlignScans(ref, cur, Pose2{0.1, 0.08, 0.02}, o);  // 8 cm along, 0.03 rad off
  ASSERT_TRUE(a.ok) << a.why;
  EXPECT_NEAR(a.T.theta, 0.05, 0.005);
  EXPECT_NEAR(a.T.x, 0.1, 0.01) << "towards the wall: known";
  // Along the wall (the robot's y): about where the prediction put it, and the covariance says it is
  // poorly known (not unknown: the normals from adjacent returns are noisy, scan_matching.cc).
  EXPECT_NEAR(a.T.y, 0.08, 0.03);
  EXPECT_GT(a.covariance(1, 1), 10 * a.covariance(0, 0));
}

TEST(ScanMatching, TurnsOnTheSpotAreMeasuredToAFewMilliradians) {
  // Turning 0.25-0.35 rad (a keyframe's worth) from 15 headings, each with its own noise draw: the
  // heading's error is what one row of 88 rays gives (about 0.004 rad rms: the lever arms along a wall
  // are short), comparable to the gyro's over a keyframe interval, which is why scan matching only
  // stands in where VO fails.
  const sim::FloorPlan room = RoomWithABox(5, 4);
  double worst = 0, worst_untrimmed = 0, sum2 = 0;
  int n = 0;
  std::uint64_t seed = 0;
  for (const double turn : {0.35, -0.35, 0.25}) {
    for (const double yaw : {0.0, 0.8, 2.0, 3.5, 5.0}) {
      const auto [ref, cur] = TwoScans(room, Pose2{2.0, 2.0, yaw}, Pose2{0.0, 0.0, turn}, ++seed);
      ScanMatchOptions o;
      o.mount = Pose2{0.12, 0.0, 0.0};
      const ScanAlignment a = AlignScans(ref, cur, Pose2{0.0, 0.0, turn}, o);
      o.fov_margin_rad = -10;  // every point paired
      const ScanAlignment u = AlignScans(ref, cur, Pose2{0.0, 0.0, turn}, o);
      if (a.ok) worst = std::max(worst, std::abs(a.T.theta - turn));
      if (a.ok) sum2 += (a.T.theta - turn) * (a.T.theta - turn), ++n;
      if (u.ok) worst_untrimmed = std::max(worst_untrimmed, std::abs(u.T.theta - turn));
    }
  }
  std::printf("heading error over 15 turns: rms %.4f, worst %.4f rad (pairing every point: worst %.4f rad)\n",
              std::sqrt(sum2 / std::max(n, 1)), worst, worst_untrimmed);
  EXPECT_LT(std::sqrt(sum2 / std::max(n, 1)), 0.006);
  EXPECT_EQ(n, 15) << "every turn aligned";
  EXPECT_LT(worst, 0.015);
}

TEST(ScanMatching, RefusesTooFewReturns) {
  std::vector<ScanPoint> few(5, ScanPoint{Eigen::Vector2d(1, 0), 0.01, 0});
  const ScanAlignment a = AlignScans(few, few, Pose2{});
  EXPECT_FALSE(a.ok);
  EXPECT_EQ(a.failure, ScanFailure::kFewReturns);
}

// Why an alignment fails tells a view that saw too little from walls that do not line up.
TEST(ScanMatching, SaysWhetherTheRowsSawTooLittleOrDidNotFit) {
  const sim::FloorPlan room = RoomWithABox(5, 4);
  const auto [ref, cur] = TwoScans(room, Pose2{1.5, 1.6, 0.3}, Pose2{0.25, 0.06, 0.12});
  ScanMatchOptions o;
  o.mount = Pose2{0.12, 0.0, 0.0};
  // Predicted 1 m off: no current point comes within the gate of a reference point.
  const ScanAlignment far = AlignScans(ref, cur, Pose2{1.25, 0.06, 0.12}, o);
  EXPECT_FALSE(far.ok);
  EXPECT_EQ(far.failure, ScanFailure::kFewPairs) << far.why;
  // The same view with every return 6 cm nearer or farther in turn: pairs enough, but they do not fit.
  std::vector<ScanPoint> bent = cur;
  for (std::size_t i = 0; i < bent.size(); ++i) bent[i].p += (i % 2 ? 0.06 : -0.06) * bent[i].p.normalized();
  const ScanAlignment poor = AlignScans(ref, bent, Pose2{0.25, 0.06, 0.12}, o);
  EXPECT_FALSE(poor.ok);
  EXPECT_EQ(poor.failure, ScanFailure::kPoorFit) << poor.why;
  EXPECT_GE(poor.pairs, o.min_pairs);
  EXPECT_GT(poor.rms_m, o.max_rms_m);
  const ScanAlignment good = AlignScans(ref, cur, Pose2{0.25, 0.06, 0.12}, o);
  EXPECT_TRUE(good.ok);
  EXPECT_EQ(good.failure, ScanFailure::kNone);
}

// Two views of a furnished room agree under their true relative pose; under one half a metre or 0.15 rad
// off (a false loop closure's size) many returns of each fall where the other saw empty space.
TEST(FreeSpaceCheck, ViewsContradictUnderAWrongRelativePose) {
  const sim::FloorPlan room = RoomWithABox(6, 5);
  FreeSpaceOptions o;
  o.mount = kDepthMount;
  double worst_true = 0, fewest_shifted = 1, fewest_turned = 1;
  for (const double yaw : {0.8, 2.0, 3.5, 5.0}) {
    const Pose2 delta{0.4, 0.1, 0.2};
    const auto [ra, rb] = TwoRows(room, Pose2{1.8, 3.4, yaw}, delta);
    const auto share = [&](const Pose2& T) {
      const FreeSpaceCheck c = CheckFreeSpace(ra, rb, T, kDepthNoise, o);
      EXPECT_GT(c.in_view, 100) << "yaw " << yaw;
      return static_cast<double>(c.violations) / std::max(c.in_view, 1);
    };
    worst_true = std::max(worst_true, share(delta));
    fewest_shifted = std::min({fewest_shifted, share(Pose2{0.9, 0.1, 0.2}), share(Pose2{0.4, 0.6, 0.2})});
    fewest_turned = std::min(fewest_turned, share(Pose2{0.4, 0.1, 0.35}));
  }
  std::printf(
      "share of returns in the other's empty space: at most %.3f under the true pose; at least %.3f "
      "shifted by 0.5 m, %.3f turned by 0.15 rad\n",
      worst_true, fewest_shifted, fewest_turned);
  EXPECT_LT(worst_true, 0.02);
  EXPECT_GT(fewest_shifted, 0.2);
  EXPECT_GT(fewest_turned, 0.04);
  // Rows without returns (+inf: empty out to range_max) contradict a return inside that range.
  DepthRow empty = TwoRows(room, Pose2{1.8, 3.4, 2.0}, Pose2{}).first;
  const DepthRow seen = empty;
  std::fill(empty.ranges.begin(), empty.ranges.end(), std::numeric_limits<float>::infinity());
  const FreeSpaceCheck none = CheckFreeSpace(empty, seen, Pose2{}, kDepthNoise, o);
  EXPECT_GT(2 * none.violations, none.in_view) << "most of what the other saw lies inside its empty range";
  // NaN: no reading, nothing known.
  std::fill(empty.ranges.begin(), empty.ranges.end(), std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(CheckFreeSpace(empty, seen, Pose2{}, kDepthNoise, o).in_view, 0);
}

TEST(RigidAlignment, RecoversTheTransformDespiteOutliers) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::uniform_real_distribution<double> where(-3.0, 3.0);
  const Pose2 truth{0.4, -0.2, 0.3};
  std::vector<PointPair> pairs;
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector2d b(where(rng), where(rng));
    const double c = std::cos(truth.theta), s = std::sin(truth.theta);
    Eigen::Vector2d a(c * b.x() - s * b.y() + truth.x, s * b.x() + c * b.y() + truth.y);
    if (i % 3 == 0) a = Eigen::Vector2d(where(rng), where(rng));  // a third are wrong matches
    pairs.push_back({a + Eigen::Vector2d(noise(rng), noise(rng)), b, 0.015});
  }
  const AlignmentResult r = AlignRansac(pairs, AlignmentOptions{});
  ASSERT_TRUE(r.ok);
  EXPECT_NEAR(r.T_a_b.x, truth.x, 0.02);
  EXPECT_NEAR(r.T_a_b.y, truth.y, 0.02);
  EXPECT_NEAR(r.T_a_b.theta, truth.theta, 0.01);
  EXPECT_GE(r.inliers.size(), 24u);
  EXPECT_LE(r.inliers.size(), 28u);
  // The covariance is consistent with the error (a loose 4-sigma check per axis).
  EXPECT_LT(std::abs(r.T_a_b.theta - truth.theta), 4 * std::sqrt(r.covariance(2, 2)) + 1e-3);
  // Too few pairs: no answer.
  pairs.resize(3);
  EXPECT_FALSE(AlignRansac(pairs, AlignmentOptions{}).ok);
}

TEST(VioEstimator, DeadReckonsAStraightLineAndLearnsTheBiasAtRest) {
  VioOptions o;
  VioEstimator vio(o);
  const double bias = 0.01;
  const std::uint32_t tpr = 4096;
  const double per_tick = 2 * M_PI * o.wheel_radius_m / tpr;
  // 10 s at rest, then 2 m straight at 0.5 m/s; the gyro reads only its bias.
  std::int64_t ticks = 0;
  for (int k = 0; k <= 700; ++k) {
    const common::TimeNs t = k * 20'000'000LL;
    vio.AddGyro({t, bias});
    vio.AddGyro({t + 10'000'000LL, bias});
    if (k > 500) ticks += static_cast<std::int64_t>(std::llround(0.5 * 0.02 / per_tick));
    vio.AddWheels({t, ticks, ticks, tpr});
  }
  const OdometryEstimate e = vio.Current();
  // The posterior from a zero prior (sigma 5 mrad/s) and 10 s of readings (sigma 1.3 mrad/s on the mean).
  EXPECT_NEAR(e.gyro_bias, bias, 0.001) << "zero-velocity updates at rest";
  EXPECT_NEAR(e.pose.x, 2.0, 0.01);
  EXPECT_NEAR(e.pose.y, 0.0, 0.02);
  EXPECT_NEAR(e.pose.theta, 0.0, 0.01);
  EXPECT_GT(vio.stats().zero_velocity_updates, 490u);
}

TEST(VioEstimator, ResumedItGoesOnInTheEarlierOdomFrameAndChainsToItsKeyframe) {
  // A restarted vio (docs/faults.md): odometry from the pose graph's newest keyframe (41, at `at`), its
  // first keyframe chained to 41 with the unknown motion added to the edge's covariance, later ones as usual.
  VioOptions o;
  o.first_keyframe_id = 1041;
  VioEstimator vio(o);
  const Pose2 at{2.0, -1.0, M_PI / 2};
  const Eigen::Matrix3d unknown = Eigen::Vector3d(0.09, 0.09, 0.12).asDiagonal();
  vio.Resume(at, 41, unknown);
  const std::uint32_t tpr = 4096;
  const double per_tick = 2 * M_PI * o.wheel_radius_m / tpr;
  std::int64_t ticks = 0;
  std::vector<KeyframeData> keyframes;
  for (int k = 0; k <= 150; ++k) {  // 1.5 m straight at 0.5 m/s, a camera frame every 100 ms
    const common::TimeNs t = k * 20'000'000LL;
    vio.AddGyro({t, 0.0});
    vio.AddGyro({t + 10'000'000LL, 0.0});
    if (k % 5 == 0) vio.AddFeatures(FeatureFrame{t, {}, {}});
    ticks += static_cast<std::int64_t>(std::llround(0.5 * 0.02 / per_tick));
    vio.AddWheels({t, ticks, ticks, tpr});
    for (auto& kf : vio.TakeKeyframes()) keyframes.push_back(std::move(kf));
  }
  const OdometryEstimate e = vio.Current();
  const Pose2 expected = at * Pose2{1.5, 0.0, 0.0};
  EXPECT_NEAR(e.pose.x, expected.x, 0.02);
  EXPECT_NEAR(e.pose.y, expected.y, 0.02);
  EXPECT_NEAR(e.pose.theta, at.theta, 0.01);
  ASSERT_GE(keyframes.size(), 3u);
  const KeyframeData& first = keyframes[0];
  EXPECT_EQ(first.id, 1041u);
  EXPECT_TRUE(first.has_edge);
  EXPECT_EQ(first.from_id, 41u);
  // At the first camera frame (every 5 cm here) past keyframe_distance_m from the resumed pose.
  EXPECT_GE(first.delta.x, o.keyframe_distance_m);
  EXPECT_LE(first.delta.x, o.keyframe_distance_m + 0.06);
  EXPECT_NEAR(first.T_odom_base.x, (at * first.delta).x, 1e-9);
  for (int i = 0; i < 3; ++i) EXPECT_GE(first.covariance(i, i), unknown(i, i)) << i;
  EXPECT_EQ(keyframes[1].from_id, 1041u);
  EXPECT_EQ(keyframes[1].id, 1042u);
  EXPECT_LT(keyframes[1].covariance(0, 0), 0.01) << "the unknown motion is added to the first edge only";
  VioEstimator started(o);
  started.AddWheels({0, 0, 0, tpr});
  EXPECT_THROW(started.Resume(at, 41, unknown), std::logic_error);
}

TEST(VioEstimator, ResumedFromItsOwnKeyframeTheEncodersBringTheMotionSince) {
  // A restarted vio with its state file (docs/faults.md): its own keyframe K, the encoder counts and the
  // gyro bias at K. The robot drove on an arc after K and stopped when the process died; the restarted
  // estimator's first wheel sample brings that motion, so it goes on where the robot is, not at K.
  VioOptions o;
  const std::uint32_t tpr = 4096;
  const double per_tick = 2 * M_PI * o.wheel_radius_m / tpr;
  const double v = 0.4, w = 0.6;  // an arc
  VioEstimator first(o);
  double left = 0, right = 0;
  std::vector<KeyframeData> keyframes;
  common::TimeNs t = 0;
  const auto drive = [&](VioEstimator& vio, int steps, bool moving) {
    for (int k = 0; k < steps; ++k, t += 20'000'000LL) {
      if (moving) {
        left += (v - 0.5 * w * o.wheel_base_m) * 0.02 / per_tick;
        right += (v + 0.5 * w * o.wheel_base_m) * 0.02 / per_tick;
      }
      vio.AddGyro({t, moving ? w : 0.0});
      vio.AddGyro({t + 10'000'000LL, moving ? w : 0.0});
      if ((t / 20'000'000LL) % 5 == 0) vio.AddFeatures(FeatureFrame{t, {}, {}});
      vio.AddWheels({t, std::llround(left), std::llround(right), tpr});
      for (auto& kf : vio.TakeKeyframes()) keyframes.push_back(std::move(kf));
    }
  };
  drive(first, 150, true);  // 3 s: 1.2 m, 1.8 rad
  ASSERT_GE(keyframes.size(), 2u);
  const KeyframeData k = keyframes.back();
  ASSERT_TRUE(k.wheels.has_value());
  drive(first, 30, true);  // 0.6 s more after K, then the process dies (the robot stops)
  const Pose2 at_death = first.Current().pose;
  const Pose2 since = pose_graph::Between(k.T_odom_base, at_death);
  ASSERT_GT(std::hypot(since.x, since.y), 0.15) << "the motion a resume from K alone would miss";

  o.first_keyframe_id = 1000;
  o.gyro_scale_sigma = 0.02;
  VioEstimator resumed(o);
  resumed.Resume(k.T_odom_base, k.id, Eigen::Matrix3d::Identity() * 1e-4, *k.wheels, k.gyro_bias, 0.01, 0.007, 0.001);
  t += 2'000'000'000LL;  // restarted 2 s later; the robot stood
  drive(resumed, 5, false);
  const Pose2 p = resumed.Current().pose;
  EXPECT_NEAR(p.x, at_death.x, 0.02);
  EXPECT_NEAR(p.y, at_death.y, 0.02);
  EXPECT_NEAR(pose_graph::WrapAngle(p.theta - at_death.theta), 0.0, 0.02);
  EXPECT_NEAR(resumed.Current().gyro_bias, k.gyro_bias, 1e-9) << "the bias learnt so far, not the prior";
  EXPECT_NEAR(resumed.Current().gyro_scale, 0.007, 1e-9) << "and the scale error";
  EXPECT_NEAR(resumed.Current().gyro_scale_sigma, 0.001, 1e-9);
  EXPECT_EQ(resumed.stats().intervals_without_gyro, 0u) << "the gap's wheel heading is not a gyro outage";
  // A malformed reference is refused.
  VioEstimator bad(o);
  WheelTicksAt none = *k.wheels;
  none.ticks_per_revolution = 0;
  EXPECT_THROW(bad.Resume(k.T_odom_base, k.id, Eigen::Matrix3d::Identity(), none, 0.0, 0.01), std::invalid_argument);
  VioEstimator bad_scale(o);
  EXPECT_THROW(
      bad_scale.Resume(k.T_odom_base, k.id, Eigen::Matrix3d::Identity(), *k.wheels, 0.0, 0.01, std::nan(""), 0.001),
      std::invalid_argument);
}

TEST(InputSequencer, ReleasesInStampOrderOnceEveryLiveStreamCaughtUp) {
  VioEstimator vio{VioOptions{}};
  InputSequencer seq(200'000'000);
  std::vector<common::TimeNs> odometry;
  auto on = [&](const OdometryEstimate& o) { odometry.push_back(o.stamp_ns); };
  // Wheels run ahead of the gyro: nothing past the gyro's latest stamp is released.
  seq.Add(GyroSample{0, 0.0});
  for (int k = 0; k <= 5; ++k) seq.Add(WheelSample{k * 20'000'000LL, 0, 0, 4096});
  seq.Add(FeatureFrame{0, {}, {}});
  seq.Release(vio, on);
  EXPECT_TRUE(odometry.empty());
  seq.Add(GyroSample{50'000'000, 0.0});
  seq.Add(FeatureFrame{100'000'000, {}, {}});
  seq.Release(vio, on);
  EXPECT_EQ(odometry, (std::vector<common::TimeNs>{20'000'000, 40'000'000}));
  // The camera goes silent: after max_wait it no longer holds the others back.
  for (int k = 3; k <= 20; ++k) seq.Add(GyroSample{k * 20'000'000LL, 0.0});
  for (int k = 6; k <= 20; ++k) seq.Add(WheelSample{k * 20'000'000LL, 0, 0, 4096});
  seq.Release(vio, on);
  EXPECT_EQ(odometry.back(), 400'000'000);
  EXPECT_EQ(seq.pending(), 0u);
}

// Tours the built-in home (sim::Tour), feeding the simulator's sensors to the estimator;
// the drift is the final position error over the distance travelled.
struct DriftResult {
  double distance_m = 0;
  double final_error_m = 0;
  double max_error_m = 0;
  double heading_error_rad = 0;
  VioStats stats;
  std::size_t keyframes = 0;
  double true_bias = 0, estimated_bias = 0, estimated_scale = 0, estimated_scale_sigma = 0;
  // Relative pose error over 10 m of travel: mean translation error (m) and mean heading error (rad).
  double rpe10_m = 0, rpe10_rad = 0;
  // The same for the chain of keyframe edges (what the pose graph receives: each edge's delta composed).
  double chain_rpe10_m = 0, chain_rpe10_rad = 0;
  // Largest gap between a keyframe's odometry pose and the first keyframe's composed with the edges.
  double chain_gap_m = 0, chain_gap_rad = 0;
};

// Mean relative pose error over every stretch of `length` metres of travel.
void RelativeError(const std::vector<double>& dist, const std::vector<Pose2>& est, const std::vector<Pose2>& gt,
                   double length, DriftResult* r) {
  double sum_t = 0, sum_r = 0;
  int n = 0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < dist.size(); i += 5) {
    while (j < dist.size() && dist[j] - dist[i] < length) ++j;
    if (j >= dist.size()) break;
    const Pose2 de = pose_graph::Between(est[i], est[j]), dg = pose_graph::Between(gt[i], gt[j]);
    sum_t += std::hypot(de.x - dg.x, de.y - dg.y);
    sum_r += std::abs(pose_graph::WrapAngle(de.theta - dg.theta));
    ++n;
  }
  r->rpe10_m = n ? sum_t / n : 0;
  r->rpe10_rad = n ? sum_r / n : 0;
}

// `use_features`: camera frames at all (else wheels + gyro only); `see_features`: with their features
// (false: a camera that sees none, only the depth rows).
// A kinder calibration than a typical robot's (the sim_bridge defaults are a typical one since
// 2026-12-21, docs/slam.md "In the band"; these were the defaults before).
void KindRobot(sim::SimOptions* so) {
  so->wheels.left_radius_error = 0.004;
  so->wheels.right_radius_error = -0.003;
  so->imu.gyro_initial_bias = 0.002;
  so->imu.gyro_scale_error = 0;
  so->features.bearing_sigma_rad = 0.005;
  so->features.range_scale_error = 0.01;
  so->features.focal_length_error = 0;
}

DriftResult Drive(bool use_features, double seconds, std::int64_t seed, bool perfect_gyro = false,
                  bool scan_matching = false, bool see_features = true, bool kind = false,
                  double gyro_scale_sigma = -1) {
  const sim::FloorPlan plan = sim::LoadPlan("home", sim::DefaultPlansDir());
  sim::SimOptions so;
  so.seed = seed;
  if (kind) KindRobot(&so);
  if (perfect_gyro) {
    so.imu.gyro_noise_density = 0;
    so.imu.gyro_bias_random_walk = 0;
    so.imu.gyro_initial_bias = 0;
    so.imu.gyro_scale_error = 0;
  }
  sim::Simulator sim(plan, so);
  VioOptions vo;
  vo.camera_mount = so.features.mount;
  vo.depth_mount = so.depth.mount;
  vo.depth_sigma_base_m = so.depth.noise_base_m;
  vo.depth_sigma_quad_per_m = so.depth.noise_quad_per_m;
  vo.scan_matching = scan_matching;
  vo.wheel_radius_m = so.robot.wheel_radius_m;
  vo.wheel_base_m = so.robot.wheel_base_m;
  vo.bearing_sigma_rad = so.features.bearing_sigma_rad;
  if (gyro_scale_sigma >= 0) vo.gyro_scale_sigma = gyro_scale_sigma;
  VioEstimator vio(vo);
  sim::Tour tour(plan, sim.dock(), static_cast<std::uint64_t>(seed));
  bool have_origin = false;
  Pose2 origin;  // T_map_odom: the ground truth at the first wheel sample
  DriftResult r;
  sim::Pose2 last_gt = sim.dock();
  std::vector<double> dist;
  std::vector<Pose2> est_track, gt_track;
  std::map<TimeNs, std::pair<double, Pose2>> gt_at;  // stamp -> (distance, ground truth)
  std::vector<KeyframeData> keyframes;
  const int ticks = static_cast<int>(seconds / so.tick_s);
  for (int k = 0; k < ticks; ++k) {
    const auto [v, w] = tour.Command(sim.world().RobotPose());
    sim.Command(k * so.tick_s < 1.0 ? 0.0 : v, k * so.tick_s < 1.0 ? 0.0 : w);
    const sim::TickOutput out = sim.Tick();
    for (const auto& g : out.imu) vio.AddGyro({g.stamp_ns, g.angular_velocity[2]});
    if (use_features) {
      for (const auto& f : out.features) {
        FeatureFrame frame{f.stamp_ns, {}, {}};
        for (const auto& o : f.observations) {
          if (see_features) frame.features.push_back({o.descriptor_id, o.bearing_rad, o.range_m, o.response});
        }
        for (const auto& d : out.depth) {
          if (d.stamp_ns != f.stamp_ns) continue;
          DepthRow row{d.stamp_ns, d.angle_min_rad, d.angle_increment_rad, d.range_min_m, d.range_max_m, d.ranges};
          frame.scan = ScanPoints(row, Pose2{vo.depth_mount[0], vo.depth_mount[1], vo.depth_mount[2]},
                                  DepthNoise{vo.depth_sigma_base_m, vo.depth_sigma_quad_per_m});
        }
        vio.AddFeatures(std::move(frame));
      }
    }
    for (const auto& s : out.wheels) vio.AddWheels({s.stamp_ns, s.left_ticks, s.right_ticks, s.ticks_per_revolution});
    if (!out.imu.empty()) r.true_bias = out.imu.back().gyro_bias_z;
    for (const auto& g : out.ground_truth) {
      const Pose2 truth{g.pose.x, g.pose.y, g.pose.yaw};
      if (!have_origin) {
        origin = truth;
        have_origin = true;
      }
      r.distance_m += std::hypot(g.pose.x - last_gt.x, g.pose.y - last_gt.y);
      last_gt = g.pose;
      gt_at[g.stamp_ns] = {r.distance_m, truth};
    }
    for (auto& kf : vio.TakeKeyframes()) keyframes.push_back(std::move(kf));
    const Pose2 est = origin * vio.Current().pose;
    const double err = std::hypot(est.x - last_gt.x, est.y - last_gt.y);
    r.max_error_m = std::max(r.max_error_m, err);
    r.final_error_m = err;
    r.heading_error_rad = std::abs(pose_graph::WrapAngle(est.theta - last_gt.yaw));
    dist.push_back(r.distance_m);
    est_track.push_back(est);
    gt_track.push_back(Pose2{last_gt.x, last_gt.y, last_gt.yaw});
  }
  RelativeError(dist, est_track, gt_track, 10.0, &r);
  std::vector<double> kf_dist;
  std::vector<Pose2> chain, kf_gt;
  Pose2 composed;
  for (const auto& kf : keyframes) {
    const auto it = gt_at.find(kf.stamp_ns);
    if (it == gt_at.end()) continue;
    if (!kf.has_edge) composed = kf.T_odom_base;
    if (kf.has_edge) composed = composed * kf.delta;
    r.chain_gap_m = std::max(r.chain_gap_m, std::hypot(composed.x - kf.T_odom_base.x, composed.y - kf.T_odom_base.y));
    r.chain_gap_rad = std::max(r.chain_gap_rad, std::abs(pose_graph::WrapAngle(composed.theta - kf.T_odom_base.theta)));
    chain.push_back(composed);
    kf_dist.push_back(it->second.first);
    kf_gt.push_back(it->second.second);
  }
  DriftResult c;
  RelativeError(kf_dist, chain, kf_gt, 10.0, &c);
  r.chain_rpe10_m = c.rpe10_m;
  r.chain_rpe10_rad = c.rpe10_rad;
  r.stats = vio.stats();
  r.estimated_bias = vio.Current().gyro_bias;
  r.estimated_scale = vio.Current().gyro_scale;
  r.estimated_scale_sigma = vio.Current().gyro_scale_sigma;
  r.keyframes = keyframes.size();
  return r;
}

class VioDrift : public ::testing::TestWithParam<std::int64_t> {};

TEST_P(VioDrift, InTheHomeItStaysBelowThreePercentOfTheDistance) {
  const DriftResult with = Drive(true, 200.0, GetParam());
  const DriftResult without = Drive(false, 200.0, GetParam());
  const DriftResult scans = Drive(true, 200.0, GetParam(), false, /*scan_matching=*/true);
  std::printf(
      "VIO: %.1f m travelled, final error %.3f m (%.2f%%), max %.3f m, heading %.4f rad; %lu VO updates, "
      "%lu too few matches, %lu gated; %lu depth scan updates, %lu failed, %lu gated; %zu keyframes\n",
      with.distance_m, with.final_error_m, 100 * with.final_error_m / with.distance_m, with.max_error_m,
      with.heading_error_rad, static_cast<unsigned long>(with.stats.vo_updates),
      static_cast<unsigned long>(with.stats.vo_too_few_matches), static_cast<unsigned long>(with.stats.vo_gated),
      static_cast<unsigned long>(scans.stats.scan_updates), static_cast<unsigned long>(scans.stats.scan_failed),
      static_cast<unsigned long>(scans.stats.scan_gated), with.keyframes);
  std::printf("with depth scan matching (scan_matching: true), per 10 m: %.3f m (%.2f%%) and %.4f rad\n", scans.rpe10_m,
              100 * scans.rpe10_m / 10.0, scans.rpe10_rad);
  std::printf("per 10 m of travel: VIO %.3f m (%.2f%%) and %.4f rad; wheels + gyro %.3f m (%.2f%%) and %.4f rad\n",
              with.rpe10_m, 10 * with.rpe10_m, with.rpe10_rad, without.rpe10_m, 10 * without.rpe10_m,
              without.rpe10_rad);
  std::printf("keyframe edges composed, per 10 m: %.3f m (%.2f%%) and %.4f rad\n", with.chain_rpe10_m,
              10 * with.chain_rpe10_m, with.chain_rpe10_rad);
  std::printf("gyro bias: true %.5f, estimated %.5f (VIO), %.5f (wheels + gyro)\n", with.true_bias, with.estimated_bias,
              without.estimated_bias);
  std::printf("wheels + gyro only: final error %.3f m (%.2f%%), max %.3f m, heading %.4f rad\n", without.final_error_m,
              100 * without.final_error_m / without.distance_m, without.max_error_m, without.heading_error_rad);
  EXPECT_GT(with.distance_m, 15.0);
  EXPECT_GT(with.stats.vo_updates, 500u);
  EXPECT_LT(with.rpe10_m, 0.3) << "drift per 10 m below 3% of the distance";
  EXPECT_LT(with.chain_rpe10_m, 0.3) << "the same for the keyframe edges the pose graph receives";
  // The odometry is the chain of keyframe edges: no correction reaches past a keyframe (which the edges
  // already sent could not follow).
  EXPECT_LT(with.chain_gap_m, 1e-6);
  EXPECT_LT(with.chain_gap_rad, 1e-6);
  EXPECT_LT(with.max_error_m / with.distance_m, 0.03);
  EXPECT_GT(with.keyframes, 20u);
  EXPECT_LT(with.rpe10_rad, without.rpe10_rad) << "the camera must help the heading";
  EXPECT_LT(with.rpe10_m, without.rpe10_m) << "and the position";
  EXPECT_GT(with.stats.vo_keyframe_updates, with.stats.vo_updates / 2) << "mostly against the keyframe";
}

// Where the camera sees no features (a bare wall, a dim room: in explorations VO finds too few matches in
// a third of the frames), the depth rows matched to the keyframe's still hold the heading and the
// position: against wheels + gyro alone, side by side on the same tour.
TEST(VioEstimator, WithoutFeaturesTheDepthScansHoldTheHeading) {
  const DriftResult scans = Drive(true, 200.0, 3, false, /*scan_matching=*/true, /*see_features=*/false);
  const DriftResult wheels = Drive(false, 200.0, 3);
  std::printf(
      "no features: depth scans %.3f m and %.4f rad per 10 m (%lu updates, %lu failed, %lu gated); wheels + "
      "gyro %.3f m and %.4f rad\n",
      scans.rpe10_m, scans.rpe10_rad, static_cast<unsigned long>(scans.stats.scan_updates),
      static_cast<unsigned long>(scans.stats.scan_failed), static_cast<unsigned long>(scans.stats.scan_gated),
      wheels.rpe10_m, wheels.rpe10_rad);
  EXPECT_EQ(scans.stats.vo_updates, 0u);
  EXPECT_GT(scans.stats.scan_updates, 1000u);
  EXPECT_LT(scans.rpe10_rad, 0.5 * wheels.rpe10_rad);
  EXPECT_LT(scans.rpe10_m, 0.5 * wheels.rpe10_m);
}

// With a typical robot's calibration errors (the defaults) the odometry drifts 1-3% of the distance in
// explorations (docs/slam.md); these gentler tours drift 0.7-1.1% at the defaults (the gyro's scale not
// estimated), 0.4-0.8% with it estimated. Bounds on both, and side by side: the errors take effect
// (against a kinder calibration), and estimating the scale takes most of the gyro's 1% off the heading:
// what is left is the camera's (its focal length error turns visual odometry 0.5% too far, which the
// filter cannot tell from the gyro's).
TEST_P(VioDrift, WithATypicalRobotsCalibrationErrorsItDriftsAboutOnePercent) {
  const DriftResult r = Drive(true, 200.0, GetParam(), false, false, true, false, /*gyro_scale_sigma=*/0.02);
  const DriftResult fixed = Drive(true, 200.0, GetParam(), false, false, true, false, /*gyro_scale_sigma=*/0);
  const DriftResult ideal = Drive(true, 200.0, GetParam(), false, false, true, /*kind=*/true, 0);
  std::printf(
      "typical robot (defaults), per 10 m, the gyro's scale estimated: %.3f m (%.2f%%) and %.4f rad, scale error "
      "%.4f +- %.4f (true "
      "0.01); the scale not estimated %.3f m and %.4f rad; kinder calibration %.3f m and %.4f rad\n",
      r.rpe10_m, 10 * r.rpe10_m, r.rpe10_rad, r.estimated_scale, r.estimated_scale_sigma, fixed.rpe10_m,
      fixed.rpe10_rad, ideal.rpe10_m, ideal.rpe10_rad);
  EXPECT_GT(fixed.rpe10_m, 0.05);
  EXPECT_LT(fixed.rpe10_m, 0.3);
  EXPECT_GT(r.rpe10_m, 0.02);
  EXPECT_LT(r.rpe10_m, 0.3);
  EXPECT_GT(fixed.rpe10_m, 1.5 * ideal.rpe10_m) << "the calibration errors take effect";
  EXPECT_LT(r.rpe10_rad, 0.9 * fixed.rpe10_rad) << "the scale estimated holds the heading better";
  EXPECT_NEAR(r.estimated_scale, 0.005, 0.004) << "the gyro's 1% less the camera's 0.5%";
}

// The gyro's timing: each reading is the rate since the previous one. Integrated that way, a noise-free,
// bias-free gyro gives the heading exactly over a 200 s tour (a forward hold was 4 mrad off per 10 m).
TEST(VioEstimator, WithAPerfectGyroTheHeadingIsExact) {
  const DriftResult r = Drive(false, 200.0, 5, /*perfect_gyro=*/true);
  EXPECT_GT(r.distance_m, 15.0);
  EXPECT_LT(r.heading_error_rad, 1e-3);
  EXPECT_LT(r.rpe10_rad, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Seeds, VioDrift, ::testing::Values(3, 5, 9));

}  // namespace
}  // namespace ralc::vio
