// The back end fed by the simulator through the odometry filter, in process: loop closures found on a tour
// of the home, none false, and the optimized trajectory well below the odometry's error.
#include "components/pose_graph/backend/backend.h"

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "components/checkpointer/proto/checkpoint.pb.h"
#include "components/evaluation/core/metrics.h"
#include "sim_bridge/core/floor_plan.h"
#include "sim_bridge/core/simulator.h"
#include "sim_bridge/core/tour.h"
#include "tests/support/harness.h"

namespace ralc::pose_graph {
namespace {

struct TourResult {
  BackendStats stats;
  std::size_t closures = 0, false_closures = 0;
  double ate_optimized_m = 0, ate_odometry_m = 0;
  std::size_t keyframes = 0;
  int max_closures_per_keyframe = 0;
  double closure_rms_m = 0, closure_rms_rad = 0;     // the closures' errors against ground truth
  std::size_t unconfirmed = 0;                       // accepted closures the depth rows did not refine
  double largest_unconfirmed_sigma_m = 0;            // their largest translation sigma
  std::map<ScanOutcome, std::size_t> scan_outcomes;  // of the accepted closures
};

// ATE after the best rigid alignment (the evaluation library's definition).
double Ate(const std::map<std::uint64_t, Pose2>& est, const std::map<std::uint64_t, Pose2>& truth) {
  std::vector<Pose2> e, t;
  for (const auto& [id, p] : est) e.push_back(p), t.push_back(truth.at(id));
  return evaluation::CompareTrajectories(e, t).ate_m;
}

// The keyframes of a tour of `plan` (built-in name or file), as vio makes them: random targets from the
// seed, or `route` when given; with each keyframe's ground truth and odometry pose.
struct TourData {
  std::vector<KeyframeInput> keyframes;
  std::map<std::uint64_t, Pose2> truth, odometry;
};

TourData SimulateTour(double seconds, std::int64_t seed, const sim::SimOptions& base = {},
                      const std::string& plan_name = "home", const std::vector<std::pair<double, double>>& route = {},
                      bool poor_gyro = true) {
  const sim::FloorPlan plan = sim::LoadPlan(plan_name, sim::DefaultPlansDir());
  sim::SimOptions so = base;
  so.seed = seed;
  // A gyro whose bias wanders ten times as fast as the default's (vio told so), as in
  // slam_multiprocess_test: with the default one a 200 s tour drifts too little to measure closures by.
  constexpr double kPoorGyroWalk = 4e-4;
  vio::VioOptions vo;
  if (poor_gyro) so.imu.gyro_bias_random_walk = vo.gyro_bias_random_walk = kPoorGyroWalk;
  sim::Simulator simulator(plan, so);
  vo.camera_mount = so.features.mount;
  vo.wheel_radius_m = so.robot.wheel_radius_m;
  vo.wheel_base_m = so.robot.wheel_base_m;
  vio::VioEstimator vio(vo);
  sim::Tour tour = route.empty() ? sim::Tour(plan, simulator.dock(), static_cast<std::uint64_t>(seed))
                                 : sim::Tour(plan, simulator.dock(), route);
  std::map<common::TimeNs, Pose2> gt_at;
  std::map<common::TimeNs, common::DepthRow> depth_at;  // the depth rows of the last second
  TourData data;
  const int ticks = static_cast<int>(seconds / so.tick_s);
  for (int k = 0; k < ticks; ++k) {
    const auto [v, w] = tour.Command(simulator.world().RobotPose());
    simulator.Command(v, w);
    const sim::TickOutput out = simulator.Tick();
    for (const auto& g : out.ground_truth) gt_at[g.stamp_ns] = Pose2{g.pose.x, g.pose.y, g.pose.yaw};
    for (const auto& d : out.depth) {
      depth_at[d.stamp_ns] =
          common::DepthRow{d.stamp_ns, d.angle_min_rad, d.angle_increment_rad, d.range_min_m, d.range_max_m, d.ranges};
      while (depth_at.size() > 10) depth_at.erase(depth_at.begin());
    }
    for (const auto& g : out.imu) vio.AddGyro({g.stamp_ns, g.angular_velocity[2]});
    for (const auto& f : out.features) {
      vio::FeatureFrame frame{f.stamp_ns, {}, {}};
      for (const auto& o : f.observations)
        frame.features.push_back({o.descriptor_id, o.bearing_rad, o.range_m, o.response});
      vio.AddFeatures(std::move(frame));
    }
    for (const auto& s : out.wheels) vio.AddWheels({s.stamp_ns, s.left_ticks, s.right_ticks, s.ticks_per_revolution});
    for (const auto& kf : vio.TakeKeyframes()) {
      KeyframeInput in;
      in.id = kf.id;
      in.stamp_ns = kf.stamp_ns;
      in.T_odom_base = kf.T_odom_base;
      in.has_edge = kf.has_edge;
      in.from_id = kf.id - 1;
      in.delta = kf.delta;
      // (The first keyframe has no edge, and a zero covariance: its information stays the identity.)
      if (kf.has_edge) in.information = ErrorFrameCovariance(kf.covariance, kf.delta.theta).inverse();
      in.features = kf.features;
      // The depth camera's row of the keyframe's frame (same stamp, as the vio node attaches it).
      if (const auto d = depth_at.find(kf.stamp_ns); d != depth_at.end()) in.depth = d->second;
      data.keyframes.push_back(std::move(in));
      // Keyframes are at camera frames, whose stamps are ground-truth stamps too (10 Hz of 50 Hz).
      auto it = gt_at.lower_bound(kf.stamp_ns);
      if (it == gt_at.end()) it = std::prev(it);
      data.truth[kf.id] = it->second;
      data.odometry[kf.id] = kf.T_odom_base;
    }
  }
  return data;
}

// A tour's keyframes through a back end with options `bo`.
TourResult Evaluate(const TourData& data, const BackendOptions& bo) {
  const auto& truth = data.truth;
  Backend backend{bo};
  for (const KeyframeInput& in : data.keyframes) backend.AddKeyframe(in);
  backend.Optimize();
  TourResult r;
  r.stats = backend.stats();
  r.keyframes = truth.size();
  std::map<std::uint64_t, int> per_keyframe;
  for (const auto& c : backend.closures()) {
    ++r.closures;
    r.max_closures_per_keyframe = std::max(r.max_closures_per_keyframe, ++per_keyframe[c.to]);
    const Pose2 t = Between(truth.at(c.from), truth.at(c.to));
    const double et = std::hypot(c.measurement.x - t.x, c.measurement.y - t.y);
    const double er = std::abs(WrapAngle(c.measurement.theta - t.theta));
    if (et > 0.25 || er > 0.1) ++r.false_closures;
    ++r.scan_outcomes[c.scan_outcome];
    EXPECT_EQ(c.scan_refined, c.scan_outcome == ScanOutcome::kRefined);
    if (!c.scan_refined) {
      ++r.unconfirmed;
      r.largest_unconfirmed_sigma_m = std::max(r.largest_unconfirmed_sigma_m, TranslationSigma(c.covariance));
    }
    r.closure_rms_m += et * et;
    r.closure_rms_rad += er * er;
  }
  if (r.closures > 0) {
    r.closure_rms_m = std::sqrt(r.closure_rms_m / static_cast<double>(r.closures));
    r.closure_rms_rad = std::sqrt(r.closure_rms_rad / static_cast<double>(r.closures));
  }
  std::map<std::uint64_t, Pose2> optimized;
  for (const auto& [id, n] : backend.graph().nodes()) optimized[id] = n.pose;
  r.ate_optimized_m = Ate(optimized, truth);
  r.ate_odometry_m = Ate(data.odometry, truth);
  return r;
}

TourResult RunTour(double seconds, std::int64_t seed, const sim::SimOptions& base = {}, const BackendOptions& bo = {},
                   const std::string& plan_name = "home", const std::vector<std::pair<double, double>>& route = {}) {
  return Evaluate(SimulateTour(seconds, seed, base, plan_name, route), bo);
}

class BackendTour : public ::testing::TestWithParam<std::int64_t> {};

TEST_P(BackendTour, ClosesLoopsWithoutFalseOnesAndHalvesTheOdometryError) {
  const TourResult r = RunTour(300.0, GetParam());
  std::printf(
      "%zu keyframes, %zu closures (%zu false); tried %lu, rejected: %lu few inliers, %lu rms, %lu weak, %lu "
      "inconsistent, %lu redundant; ATE optimized %.3f m vs odometry %.3f m; %lu optimizations, mean %.2f ms\n",
      r.keyframes, r.closures, r.false_closures, static_cast<unsigned long>(r.stats.candidates_tried),
      static_cast<unsigned long>(r.stats.rejected_few_inliers), static_cast<unsigned long>(r.stats.rejected_rms),
      static_cast<unsigned long>(r.stats.rejected_weak), static_cast<unsigned long>(r.stats.rejected_inconsistent),
      static_cast<unsigned long>(r.stats.rejected_redundant), r.ate_optimized_m, r.ate_odometry_m,
      static_cast<unsigned long>(r.stats.optimizations),
      1e3 * r.stats.total_optimization_s / std::max<std::uint64_t>(1, r.stats.optimizations));
  // Candidates ranked by distance and heading find 76-145 closures on these seeds (by distance alone:
  // 25-66).
  EXPECT_GE(r.closures, 70u);
  EXPECT_EQ(r.false_closures, 0u);
  EXPECT_LE(r.ate_optimized_m, 0.5 * r.ate_odometry_m);
}

INSTANTIATE_TEST_SUITE_P(Seeds, BackendTour, ::testing::Values(3, 5, 9));

TEST(BackendTourOptions, MaxAcceptedKeepsTheMostPreciseClosuresOfEachKeyframe) {
  BackendOptions one;
  one.loop_closure.max_accepted = 1;
  // Without the stereo calibration errors: with them (the defaults) this short tour's odometry is
  // stretched by the range scale (1.5%), which closures between nearby keyframes do not undo, and its ATE
  // (0.061 m) is that stretch, as the optimized one is (0.063 m; docs/slam.md "In the band").
  sim::SimOptions so;
  so.features.range_scale_error = 0;
  so.features.focal_length_error = 0;
  const TourResult all = RunTour(150.0, 3, so);
  const TourResult r = RunTour(150.0, 3, so, one);
  // At most one closure per keyframe; the verified rest counted as redundant.
  EXPECT_EQ(r.max_closures_per_keyframe, 1);
  EXPECT_GT(all.max_closures_per_keyframe, 1);
  EXPECT_GT(r.stats.rejected_redundant, 0u);
  EXPECT_EQ(all.stats.rejected_redundant, 0u);
  EXPECT_GT(r.closures, 0u);
  EXPECT_LT(r.closures, all.closures);
  EXPECT_EQ(r.false_closures, 0u);
  std::printf("max_accepted 1: %zu closures, ATE %.3f m; 3: %zu closures, ATE %.3f m; odometry %.3f m\n", r.closures,
              r.ate_optimized_m, all.closures, all.ate_optimized_m, r.ate_odometry_m);
  EXPECT_LT(r.ate_optimized_m, r.ate_odometry_m);
}

// A closure the depth rows do not confirm stands on its features alone and, with the option, must be
// more precise (max_sigma_unconfirmed_m); at max_sigma_m (the default) the bound changes nothing.
TEST(BackendTourOptions, ClosuresTheDepthRowsDoNotConfirmMustBeMorePrecise) {
  BackendOptions inert;
  inert.loop_closure.max_sigma_unconfirmed_m = inert.loop_closure.max_sigma_m;
  BackendOptions tighter;  // the measured alternative (docs/slam.md)
  tighter.loop_closure.max_sigma_unconfirmed_m = 0.08;
  BackendOptions strict;
  strict.loop_closure.max_sigma_unconfirmed_m = 0.04;
  const TourResult d = RunTour(150.0, 3, {}, tighter);
  const TourResult i = RunTour(150.0, 3, {}, inert);
  const TourResult s = RunTour(150.0, 3, {}, strict);
  std::printf(
      "unconfirmed closures (largest sigma): bound at max_sigma_m (default) %zu (%.3f m), 0.08 m %zu (%.3f m), "
      "0.04 m %zu (%.3f m); rejected %lu / %lu / %lu\n",
      i.unconfirmed, i.largest_unconfirmed_sigma_m, d.unconfirmed, d.largest_unconfirmed_sigma_m, s.unconfirmed,
      s.largest_unconfirmed_sigma_m, static_cast<unsigned long>(i.stats.rejected_unconfirmed),
      static_cast<unsigned long>(d.stats.rejected_unconfirmed),
      static_cast<unsigned long>(s.stats.rejected_unconfirmed));
  EXPECT_EQ(i.stats.rejected_unconfirmed, 0u);
  ASSERT_GT(i.unconfirmed, 0u);
  EXPECT_GT(i.largest_unconfirmed_sigma_m, 0.04);  // the strict bound has something to refuse
  EXPECT_GT(s.stats.rejected_unconfirmed, 0u);
  EXPECT_LE(s.largest_unconfirmed_sigma_m, 0.04 + 1e-9);
  EXPECT_LE(d.largest_unconfirmed_sigma_m, 0.08 + 1e-9);
  EXPECT_GT(d.stats.rejected_unconfirmed, 0u);
  EXPECT_GT(s.closures, 0u);
  EXPECT_EQ(s.false_closures, 0u);
}

TEST(BackendTourRobustness, ManyRepeatedDescriptorsGiveNoFalseClosure) {
  // 70% of the landmarks share 4 descriptors: descriptor matching alone would pair most features wrongly.
  sim::SimOptions so;
  so.features.repeated_fraction = 0.7;
  so.features.repeated_descriptors = 4;
  for (const std::int64_t seed : {4, 6}) {
    const TourResult r = RunTour(300.0, seed, so);
    std::printf(
        "repeated descriptors, seed %ld: %zu closures (%zu false), %lu inconsistent, %lu few inliers; ATE "
        "%.3f m vs odometry %.3f m\n",
        static_cast<long>(seed), r.closures, r.false_closures,
        static_cast<unsigned long>(r.stats.rejected_inconsistent),
        static_cast<unsigned long>(r.stats.rejected_few_inliers), r.ate_optimized_m, r.ate_odometry_m);
    EXPECT_EQ(r.false_closures, 0u) << "seed " << seed;
    EXPECT_LT(r.ate_optimized_m, r.ate_odometry_m) << "seed " << seed;
  }
}

// A typical robot's stereo calibration (range scale +1.5%, focal length +0.5%: docs/slam.md "In the band")
// biases every feature alignment; the depth rows do not share it, and the closures they refine are
// closer to the truth.
TEST(BackendScanRefinement, DepthRowsTakeTheStereoCalibrationOutOfTheClosures) {
  sim::SimOptions so;
  so.features.range_scale_error = 0.015;
  so.features.focal_length_error = 0.005;
  BackendOptions features_only;
  features_only.loop_closure.scan_refinement.enabled = false;
  for (const std::int64_t seed : {3, 5}) {
    const TourResult off = RunTour(300.0, seed, so, features_only);
    const TourResult on = RunTour(300.0, seed, so);
    std::printf(
        "seed %ld: features only %zu closures, error rms %.4f m %.5f rad, ATE %.3f m; refined %lu of %zu (%lu "
        "failed, %lu inconsistent), error rms %.4f m %.5f rad, ATE %.3f m (odometry %.3f m)\n",
        static_cast<long>(seed), off.closures, off.closure_rms_m, off.closure_rms_rad, off.ate_optimized_m,
        static_cast<unsigned long>(on.stats.scan_refined), on.closures,
        static_cast<unsigned long>(on.stats.scan_failed), static_cast<unsigned long>(on.stats.scan_inconsistent),
        on.closure_rms_m, on.closure_rms_rad, on.ate_optimized_m, on.ate_odometry_m);
    EXPECT_EQ(off.stats.scan_refined, 0u);
    EXPECT_EQ(off.scan_outcomes.at(ScanOutcome::kOff), off.closures) << "with refinement off, every closure says so";
    EXPECT_GT(on.stats.scan_refined, on.closures / 2) << "seed " << seed;
    EXPECT_EQ(on.scan_outcomes.count(ScanOutcome::kOff), 0u) << "with it on, every closure has the rows' verdict";
    EXPECT_EQ(on.scan_outcomes.at(ScanOutcome::kRefined), on.closures - on.unconfirmed);
    EXPECT_LT(on.closure_rms_m, 0.8 * off.closure_rms_m) << "seed " << seed;
    EXPECT_EQ(on.false_closures, 0u) << "seed " << seed;
    EXPECT_LE(on.ate_optimized_m, 0.5 * on.ate_odometry_m) << "seed " << seed;
  }
}

// Explore-Bench's "loop" (tests/data/explore_bench): one and a half laps of a square corridor, 3 m wide.
TEST(BackendLoop, LapsOfExploreBenchLoop) {
  const std::string plan = ralc::testing::SourcePath("tests/data/explore_bench/loop.yaml");
  const TourResult r = RunTour(400.0, 3, {}, {}, plan, {{-8.5, 8.5}, {-8.5, -8.5}, {8.5, -8.5}, {8.5, 8.5}});
  std::printf("loop: %zu keyframes, %zu closures (%zu false); tried %lu, few inliers %lu, weak %lu; ATE %.3f vs %.3f\n",
              r.keyframes, r.closures, r.false_closures, static_cast<unsigned long>(r.stats.candidates_tried),
              static_cast<unsigned long>(r.stats.rejected_few_inliers),
              static_cast<unsigned long>(r.stats.rejected_weak), r.ate_optimized_m, r.ate_odometry_m);
  EXPECT_EQ(r.false_closures, 0u);
  EXPECT_LE(r.ate_optimized_m, 0.5 * r.ate_odometry_m);
}

}  // namespace
}  // namespace ralc::pose_graph

namespace ralc::pose_graph {
namespace {

// Region marginalization in the back end: protected anchors (earlier regions') and the newest keyframe stay;
// every removed keyframe keeps a pose through its attachment, and its stamp.
TEST(BackendMarginalizeRegion, KeepsGaugeProtectedAndNewestAndPlacesTheRemovedOnes) {
  Backend backend{BackendOptions{}};
  for (std::uint64_t id = 1; id <= 20; ++id) {
    KeyframeInput in;
    in.id = id;
    in.stamp_ns = static_cast<common::TimeNs>(id) * 1'000'000'000;
    in.T_odom_base = Pose2{0.5 * static_cast<double>(id - 1), 0.1 * std::sin(static_cast<double>(id)), 0.05};
    in.has_edge = id > 1;
    in.from_id = id - 1;
    if (in.has_edge) {
      const Pose2 p{0.5 * static_cast<double>(id - 2), 0.1 * std::sin(static_cast<double>(id - 1)), 0.05};
      in.delta = Between(p, in.T_odom_base);
    }
    in.information = Eigen::Matrix3d::Identity() * 100;
    backend.AddKeyframe(in);
  }
  backend.Optimize();
  const auto before = backend.AllKeyframePoses();
  ASSERT_EQ(before.size(), 20u);
  std::vector<NodeId> kept;
  // The whole chain: 20 is the newest, 7 protected (an earlier region's anchor). (No node is fixed: the
  // optimizer holds the lowest id of each connected piece, whichever remains.)
  const MarginalizationReport r = backend.MarginalizeRegion(-1, -1, 100, 1, 2, &kept, {7});
  ASSERT_EQ(kept.size(), 2u);
  for (const NodeId k : kept) EXPECT_TRUE(backend.graph().HasNode(k)) << "anchor " << k;
  EXPECT_EQ(r.removed, 20u - 2u - 2u);
  EXPECT_TRUE(backend.graph().HasNode(7));
  EXPECT_TRUE(backend.graph().HasNode(20));
  EXPECT_EQ(backend.graph().num_nodes(), 4u);
  EXPECT_EQ(backend.stats().marginalized, r.removed);
  backend.Optimize();
  const auto after = backend.AllKeyframePoses();
  ASSERT_EQ(after.size(), 20u);
  std::size_t out_of_graph = 0;
  for (const auto& [id, k] : after) {
    out_of_graph += k.in_graph ? 0 : 1;
    EXPECT_EQ(k.stamp_ns, static_cast<common::TimeNs>(id) * 1'000'000'000) << id;
    EXPECT_NEAR(k.pose.x, before.at(id).pose.x, 1e-6) << id;
    EXPECT_NEAR(k.pose.y, before.at(id).pose.y, 1e-6) << id;
    EXPECT_NEAR(k.pose.theta, before.at(id).pose.theta, 1e-6) << id;
    EXPECT_EQ(backend.stamp_of(id), k.stamp_ns);
  }
  EXPECT_EQ(out_of_graph, r.removed);
  // Nothing left to take: a second request over the same place removes nothing and keeps what is there.
  const auto again = backend.MarginalizeRegion(-1, -1, 100, 1, 2, &kept, {7, kept[0], kept[1]});
  EXPECT_EQ(again.removed, 0u);
}

// The look-around at the dock (quarter turns on the spot), then a drive away; the whole of it
// marginalized with two anchors. The keyframes within 0.5 m of the dock keep their features; after a
// rejoin, and only then, they are loop-closure candidates for relocalize_keyframes keyframes.
TEST(BackendMarginalizeRegion, TheDocksViewsKeepTheirFeaturesForARelocalization) {
  BackendOptions o;
  o.relocalize_keyframes = 5;
  Backend backend{o};
  // Keyframes 1-7: pose and features; 2-5 turn on the spot; 8-19 drive away.
  const std::vector<std::pair<Pose2, std::size_t>> at = {{{0, 0, 0}, 10},     {{0, 0, 1.6}, 30}, {{0, 0, 3.1}, 30},
                                                         {{0, 0, -1.5}, 30},  {{0, 0, 0.05}, 5}, {{0.1, 0, 0}, 40},
                                                         {{0.4, 0, -0.1}, 50}};
  std::vector<Pose2> poses;
  for (const auto& [p, f] : at) poses.push_back(p);
  for (int i = 1; i <= 12; ++i) poses.push_back(Pose2{0.4 + 0.5 * i, 0.0, 0.0});
  const auto input = [&](std::size_t i) {
    KeyframeInput in;
    in.id = i + 1;
    in.stamp_ns = static_cast<common::TimeNs>(i + 1) * 1'000'000'000;
    in.T_odom_base = poses[i];
    in.has_edge = i > 0;
    in.from_id = i;
    if (in.has_edge) in.delta = Between(poses[i - 1], poses[i]);
    in.information = Eigen::Matrix3d::Identity() * 100;
    in.features.resize(i < at.size() ? at[i].second : 20);
    return in;
  };
  for (std::size_t i = 0; i < poses.size(); ++i) backend.AddKeyframe(input(i));
  backend.Optimize();
  std::set<NodeId> all;
  for (const auto& [id, n] : backend.graph().nodes()) all.insert(id);
  EXPECT_EQ(backend.DockViews(all), (std::set<NodeId>{1, 2, 3, 4, 5, 6, 7}));  // 8 is 0.9 m away
  std::vector<NodeId> kept;
  backend.MarginalizeRegion(-1, -1, 100, 1, 2, &kept);
  const std::set<NodeId> anchors(kept.begin(), kept.end());
  for (NodeId id = 1; id <= 18; ++id) {
    if (backend.graph().HasNode(id)) continue;  // an anchor
    EXPECT_EQ(backend.features_of(id), id <= 7 ? input(id - 1).features.size() : 0u) << id;
  }
  EXPECT_EQ(backend.graph().num_nodes(), anchors.size() + 1);  // nodes as without the views: anchors, newest
  // No relocalization without a rejoin; after one, for relocalize_keyframes keyframes.
  EXPECT_EQ(backend.relocalizing(), 0);
  backend.Rejoin(Pose2{0, 0, 0}, Pose2{5, 0, 0}, Eigen::Matrix3d::Identity() * 40);
  KeyframeInput k = input(0);
  k.id = 40;
  k.has_edge = false;  // its predecessor was made before the restore
  k.T_odom_base = Pose2{5, 0, 0};
  backend.AddKeyframe(k);
  EXPECT_EQ(backend.relocalizing(), 4);
  for (NodeId id = 41; id <= 45; ++id) {
    k.id = id;
    k.has_edge = true;
    k.from_id = id - 1;
    k.delta = Pose2{};
    backend.AddKeyframe(k);
  }
  EXPECT_EQ(backend.relocalizing(), 0);
}

// Two laps of Explore-Bench loop; once the first has closed, everything but three anchors and the newest
// keyframe is marginalized. With marginalized_candidates the rest of the tour closes against the
// marginalized keyframes, each closure a factor from the anchor the keyframe hangs on, none false, and
// every such factor agrees with the ground truth of its two ends; the graph keeps no more nodes than
// when only the three anchors can be matched, and the trajectory stays well below the odometry's error
// and within 0.03 m of that run's. (On this tour the anchors alone see the second lap through: the
// gain is on the bench, where later passes through a completed region found no anchor to close with,
// docs/slam.md.)
TEST(BackendMarginalizedCandidates, ALaterPassClosesAgainstMarginalizedKeyframesThroughTheirAnchors) {
  const std::string plan = ralc::testing::SourcePath("tests/data/explore_bench/loop.yaml");
  const TourData data = SimulateTour(
      420.0, 5, {}, plan,
      {{-8.5, 8.5}, {-8.5, -8.5}, {8.5, -8.5}, {8.5, 8.5}, {-8.5, 8.5}, {-8.5, -8.5}, {8.5, -8.5}, {8.5, 8.5}});
  ASSERT_GT(data.keyframes.size(), 300u);
  struct Result {
    BackendStats stats;
    std::size_t false_closures = 0, nodes = 0, anchor_factors = 0, anchor_factors_off = 0;
    double ate_m = 0;
  };
  const auto run = [&](bool marginalized_candidates) {
    BackendOptions bo;
    bo.loop_closure.marginalized_candidates = marginalized_candidates;
    Backend backend{bo};
    const std::size_t at = data.keyframes.size() * 7 / 10;  // the first lap closed
    std::set<NodeId> anchors;
    for (std::size_t i = 0; i < data.keyframes.size(); ++i) {
      backend.AddKeyframe(data.keyframes[i]);
      if (i + 1 == at) {
        std::vector<NodeId> kept;
        const MarginalizationReport m = backend.MarginalizeRegion(-1e3, -1e3, 1e3, 1e3, 3, &kept);
        EXPECT_EQ(m.removed, at - 4) << "all but three anchors and the newest";
      }
    }
    backend.Optimize();
    Result r;
    r.stats = backend.stats();
    r.nodes = backend.graph().num_nodes();
    for (const auto& c : backend.closures()) {
      const Pose2 t = Between(data.truth.at(c.from), data.truth.at(c.to));
      if (std::hypot(c.measurement.x - t.x, c.measurement.y - t.y) > 0.25 ||
          std::abs(WrapAngle(c.measurement.theta - t.theta)) > 0.1) {
        ++r.false_closures;
      }
    }
    // The factors a closure to a marginalized keyframe became: from a node to a keyframe of the last
    // 30%, not one of the closures' own pairs. Their measurement against the truth of their two ends.
    std::set<std::pair<NodeId, NodeId>> direct;
    for (const auto& c : backend.closures()) direct.insert({c.from, c.to});
    for (const auto& f : backend.graph().relatives()) {
      if (f.kind != FactorKind::kLoopClosure || direct.count({f.from, f.to}) != 0) continue;
      ++r.anchor_factors;
      const Pose2 t = Between(data.truth.at(f.from), data.truth.at(f.to));
      EXPECT_LT(std::hypot(f.measurement.x - t.x, f.measurement.y - t.y), 0.3) << f.from << " -> " << f.to;
      EXPECT_LT(std::abs(WrapAngle(f.measurement.theta - t.theta)), 0.1) << f.from << " -> " << f.to;
    }
    std::map<std::uint64_t, Pose2> all;
    for (const auto& [id, k] : backend.AllKeyframePoses()) all[id] = k.pose;
    r.ate_m = Ate(all, data.truth);
    return r;
  };
  const Result on = run(true), off = run(false);
  const double odometry = Ate(data.odometry, data.truth);
  std::printf(
      "after the first lap's marginalization: %lu closures, %lu to marginalized keyframes (%zu factors from "
      "their anchors), ATE %.3f m; the anchors only: %lu closures, ATE %.3f m; odometry %.3f m; %zu keyframes, "
      "%zu nodes\n",
      static_cast<unsigned long>(on.stats.closures_accepted),
      static_cast<unsigned long>(on.stats.closures_marginalized), on.anchor_factors, on.ate_m,
      static_cast<unsigned long>(off.stats.closures_accepted), off.ate_m, odometry, data.keyframes.size(), on.nodes);
  EXPECT_EQ(on.false_closures, 0u);
  EXPECT_EQ(off.false_closures, 0u);
  EXPECT_GE(on.stats.closures_marginalized, 20u);
  EXPECT_EQ(off.stats.closures_marginalized, 0u);
  EXPECT_EQ(off.anchor_factors, 0u);
  EXPECT_GE(on.anchor_factors, 1u);
  EXPECT_EQ(on.nodes, off.nodes);
  EXPECT_LE(on.ate_m, 0.5 * odometry);
  EXPECT_LE(on.ate_m, off.ate_m + 0.03);
}

// A checkpoint in the middle of a tour (after a region was marginalized, so marginal factors and
// attachments are in it), through bytes and back into a new back end: the rest of the tour gives that
// back end exactly the state the uninterrupted one reaches.
TEST(BackendCheckpoint, ARestoredBackEndGoesOnExactlyAsTheOriginal) {
  const TourData data = SimulateTour(160, 3);
  ASSERT_GT(data.keyframes.size(), 100u);
  const std::size_t half = data.keyframes.size() / 2;
  Backend original{BackendOptions{}};
  for (std::size_t i = 0; i < half; ++i) original.AddKeyframe(data.keyframes[i]);
  original.Optimize();
  const Pose2 at = original.graph().node(data.keyframes[half / 2].id).pose;
  std::vector<NodeId> kept;
  const auto report = original.MarginalizeRegion(at.x - 1.5, at.y - 1.5, at.x + 1.5, at.y + 1.5, 2, &kept);
  ASSERT_GT(report.removed, 5u);
  ASSERT_FALSE(original.graph().denses().empty() && original.stats().marginalized == 0);
  // A few keyframes after the last optimization, so that the schedule's count is part of the state.
  std::size_t next = half;
  for (; next < half + 3; ++next) original.AddKeyframe(data.keyframes[next]);

  checkpoint::PoseGraphState state;
  original.Snapshot(&state);
  std::string bytes;
  ASSERT_TRUE(state.SerializeToString(&bytes));
  checkpoint::PoseGraphState parsed;
  ASSERT_TRUE(parsed.ParseFromString(bytes));
  Backend restored{BackendOptions{}};
  restored.Restore(parsed);

  // The same state at once (timings aside, which are wall clock)...
  auto comparable = [](const Backend& b) {
    checkpoint::PoseGraphState s;
    b.Snapshot(&s);
    s.mutable_stats()->erase("last_optimization_s");
    s.mutable_stats()->erase("total_optimization_s");
    s.mutable_stats()->erase("total_optimization_cpu_s");
    return s;
  };
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(comparable(original), comparable(restored)));
  EXPECT_EQ(restored.graph().num_nodes(), original.graph().num_nodes());
  EXPECT_EQ(restored.graph().num_factors(), original.graph().num_factors());
  // ... and after the rest of the tour.
  EXPECT_GT(state.since_optimization(), 0);
  for (std::size_t i = next; i < data.keyframes.size(); ++i) {
    const auto a = original.AddKeyframe(data.keyframes[i]);
    const auto b = restored.AddKeyframe(data.keyframes[i]);
    ASSERT_EQ(a.size(), b.size()) << "keyframe " << data.keyframes[i].id;
  }
  original.Optimize();
  restored.Optimize();
  EXPECT_GT(original.closures().size(), 0u);
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(comparable(original), comparable(restored)));
  const auto pa = original.AllKeyframePoses(), pb = restored.AllKeyframePoses();
  ASSERT_EQ(pa.size(), pb.size());
  for (const auto& [id, k] : pa) {
    EXPECT_EQ(k.pose.x, pb.at(id).pose.x) << id;
    EXPECT_EQ(k.pose.y, pb.at(id).pose.y) << id;
    EXPECT_EQ(k.pose.theta, pb.at(id).pose.theta) << id;
    EXPECT_EQ(k.in_graph, pb.at(id).in_graph) << id;
  }
  EXPECT_EQ(original.MapFromOdom().x, restored.MapFromOdom().x);
}

// After a restore under a robot put back at the dock: the first keyframe whose odometry edge leads
// nowhere is placed where the robot was put (plus its odometry since), tied to the nearest node, not
// where the odometry alone (which never saw the robot carried) would put it.
TEST(BackendCheckpoint, TheFirstKeyframeAfterARestoreJoinsTheGraphWhereTheRobotWasPut) {
  Backend b{BackendOptions{}};
  for (std::uint64_t id = 1; id <= 5; ++id) {
    KeyframeInput in;
    in.id = id;
    in.T_odom_base = Pose2{0.5 * static_cast<double>(id - 1), 0, 0};
    in.has_edge = id > 1;
    in.from_id = id - 1;
    in.delta = Pose2{0.5, 0, 0};
    in.information = Eigen::Matrix3d::Identity() * 100;
    b.AddKeyframe(in);
  }
  EXPECT_THROW(b.Rejoin(Pose2{}, Pose2{}, Eigen::Matrix3d::Zero()), std::invalid_argument);
  // The odometry says the robot is at (10, 3) (it drove on, then was carried); it is at the dock (0, 0)
  // facing +y, and has turned 0.3 rad since that moment.
  b.Rejoin(Pose2{0, 0, M_PI / 2}, Pose2{10, 3, 0}, Eigen::Matrix3d::Identity() * 400);
  EXPECT_TRUE(b.rejoin_pending());
  const std::size_t factors = b.graph().relatives().size();
  KeyframeInput k;
  k.id = 40;
  k.T_odom_base = Pose2{10, 3, 0.3};
  k.has_edge = true;
  k.from_id = 39;  // made before the restore: not in the graph
  k.delta = Pose2{0.1, 0, 0};
  k.information = Eigen::Matrix3d::Identity() * 100;
  b.AddKeyframe(k);
  EXPECT_FALSE(b.rejoin_pending());
  const Pose2 p = b.graph().node(40).pose;
  EXPECT_NEAR(p.x, 0, 1e-12);
  EXPECT_NEAR(p.y, 0, 1e-12);
  EXPECT_NEAR(p.theta, M_PI / 2 + 0.3, 1e-12);
  ASSERT_EQ(b.graph().relatives().size(), factors + 1);
  const RelativeFactor& f = b.graph().relatives().back();
  EXPECT_EQ(f.from, 1u) << "the nearest node, at the dock";
  EXPECT_EQ(f.to, 40u);
  // The next one chains by odometry as usual, and an optimization keeps the joined piece in place.
  KeyframeInput k2 = k;
  k2.id = 41;
  k2.from_id = 40;
  k2.T_odom_base = Pose2{10.1, 3, 0.3};
  b.AddKeyframe(k2);
  b.Optimize();
  EXPECT_NEAR(b.graph().node(40).pose.x, 0, 1e-6);
  EXPECT_NEAR(b.graph().node(41).pose.y, 0.1 * std::sin(M_PI / 2 + 0.3) + 0, 0.02);
}

TEST(BackendCheckpoint, AnInconsistentStateIsRefusedAndChangesNothing) {
  Backend b{BackendOptions{}};
  KeyframeInput k;
  k.id = 1;
  b.AddKeyframe(k);
  checkpoint::PoseGraphState good;
  b.Snapshot(&good);
  struct Case {
    const char* what;
    std::function<void(checkpoint::PoseGraphState&)> damage;
  };
  const std::vector<Case> cases = {
      {"a factor to a missing node",
       [](auto& s) {
         auto* f = s.add_relatives();
         f->set_from(1);
         f->set_to(9);
         for (int i = 0; i < 9; ++i) f->add_information(i % 4 == 0 ? 1.0 : 0.0);
       }},
      {"a short matrix", [](auto& s) { s.add_priors()->set_node(1); }},
      {"a node twice", [](auto& s) { s.add_nodes()->set_id(1); }},
      {"an attachment to nowhere",
       [](auto& s) {
         auto* a = s.add_marginalized();
         a->set_id(5);
         a->set_to(6);
       }},
      {"an order naming an unknown keyframe", [](auto& s) { s.add_order(42); }},
      // Found by fuzz_checkpoint_state: cast to the counter's integer type (undefined behaviour).
      {"a counter out of its type's range", [](auto& s) { (*s.mutable_stats())["keyframes"] = -5e303; }},
      {"a counter that is not whole", [](auto& s) { (*s.mutable_stats())["optimizations"] = 2.5; }},
      {"a loop closure's unknown scan outcome",
       [](auto& s) {
         auto* c = s.add_closures();
         for (int i = 0; i < 9; ++i) c->add_covariance(i % 4 == 0 ? 0.01 : 0.0);
         c->set_scan_outcome(99);
       }},
      {"a time that is not finite",
       [](auto& s) { (*s.mutable_stats())["total_optimization_s"] = std::numeric_limits<double>::infinity(); }},
  };
  Backend target{BackendOptions{}};
  for (std::uint64_t id : {10, 11}) {
    KeyframeInput in;
    in.id = id;
    in.has_edge = id == 11;
    in.from_id = 10;
    target.AddKeyframe(in);
  }
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    checkpoint::PoseGraphState s = good;
    c.damage(s);
    EXPECT_THROW(target.Restore(s), std::invalid_argument);
    EXPECT_EQ(target.graph().num_nodes(), 2u);
    EXPECT_TRUE(target.graph().HasNode(11));
  }
}

// Candidate selection compared on one long random tour (an experiment, not a check: it prints the figures
// and is skipped unless RALC_LC_EXPERIMENT names a plan; RALC_LC_SECONDS and RALC_LC_SEEDS tune it). At
// the simulator's default calibration, as an exploration sees it.
TEST(BackendCandidateExperiment, UnmodelledErrorsAndCandidates) {
  const char* plan = std::getenv("RALC_LC_EXPERIMENT");
  if (plan == nullptr) GTEST_SKIP() << "set RALC_LC_EXPERIMENT=PLAN (built-in name or file) to run";
  const double seconds = std::getenv("RALC_LC_SECONDS") ? std::atof(std::getenv("RALC_LC_SECONDS")) : 1200.0;
  const int seeds = std::getenv("RALC_LC_SEEDS") ? std::atoi(std::getenv("RALC_LC_SEEDS")) : 2;
  struct Variant {
    const char* name;
    int max_candidates;
    double unmodelled_m, unmodelled_rad;
  };
  const Variant variants[] = {{"default", 3, 0, 0},
                              {"unmodelled 0.2 m, 0.02 rad", 3, 0.2, 0.02},
                              {"unmodelled 0.4 m, 0.04 rad", 3, 0.4, 0.04},
                              {"6 candidates tried", 6, 0, 0}};
  // RALC_LC_KICK_RAD at RALC_LC_KICK_S: a heading error the odometry does not know of (a bump), added to
  // the first keyframe edge after that time.
  const double kick_rad = std::getenv("RALC_LC_KICK_RAD") ? std::atof(std::getenv("RALC_LC_KICK_RAD")) : 0.0;
  const double kick_s = std::getenv("RALC_LC_KICK_S") ? std::atof(std::getenv("RALC_LC_KICK_S")) : 400.0;
  // RALC_LC_ROUTE: a ground_truth.csv (stamp_ns,x,y,yaw) whose path the tour follows, one point a metre.
  std::vector<std::pair<double, double>> route;
  if (const char* gt = std::getenv("RALC_LC_ROUTE")) {
    std::FILE* file = std::fopen(gt, "r");
    ASSERT_NE(file, nullptr) << gt;
    char line[256];
    double lx = 1e9, ly = 1e9;
    while (std::fgets(line, sizeof line, file) != nullptr) {
      long long stamp = 0;
      double x = 0, y = 0, yaw = 0;
      if (std::sscanf(line, "%lld,%lf,%lf,%lf", &stamp, &x, &y, &yaw) != 4) continue;
      if (std::hypot(x - lx, y - ly) >= 1.0) route.emplace_back(x, y), lx = x, ly = y;
    }
    std::fclose(file);
  }
  for (int seed = 1; seed <= seeds; ++seed) {
    TourData data = SimulateTour(seconds, seed, {}, plan, route, /*poor_gyro=*/false);
    if (kick_rad != 0) {
      bool kicked = false;
      Pose2 previous;
      for (KeyframeInput& in : data.keyframes) {
        if (!kicked && in.has_edge && in.stamp_ns > static_cast<common::TimeNs>(kick_s * 1e9)) {
          in.delta.theta += kick_rad;
          kicked = true;
        }
        if (kicked && in.has_edge) in.T_odom_base = previous * in.delta;
        data.odometry[in.id] = in.T_odom_base;
        previous = in.T_odom_base;
      }
    }
    std::printf("seed %d: %zu keyframes, odometry ATE %.3f m\n", seed, data.keyframes.size(),
                Ate(data.odometry, data.truth));
    for (const Variant& v : variants) {
      BackendOptions bo;
      bo.loop_closure.max_candidates = v.max_candidates;
      bo.loop_closure.unmodelled_sigma_m = v.unmodelled_m;
      bo.loop_closure.unmodelled_sigma_rad = v.unmodelled_rad;
      const TourResult r = Evaluate(data, bo);
      std::printf("  %-26s closures %4zu (false %zu), tried %5zu, ATE %.3f m\n", v.name, r.closures, r.false_closures,
                  static_cast<std::size_t>(r.stats.candidates_tried), r.ate_optimized_m);
    }
  }
}

// A recovery's rejoin, 0.3 m off, closes with the dock's views and is then dropped. Explore-Bench loop:
// the robot leaves the dock, its region is marginalized (two anchors, far from the dock), it comes round
// the loop and is put back into the restored graph at the dock with an estimate 0.3 m and 3 degrees off
// (the keyframes in between never reach the back end, as after a restore). With relocalize_keyframes
// it closes with the dock's marginalized views, the rejoin's factor goes, and the new keyframes lie
// where they are; without, nothing at the dock is left to close with and they stay off by the rejoin.
TEST(BackendRelocalization, ARejoinOffByAThirdOfAMetreClosesWithTheDocksViewsAndIsDropped) {
  const std::string plan = ralc::testing::SourcePath("tests/data/explore_bench/loop.yaml");
  // From the dock (8.25, 8.25) west along the top corridor, round the loop, back through the dock's
  // corner (keyframes 236-250, turning there) and west again.
  const TourData data =
      SimulateTour(260.0, 5, {}, plan, {{-8.5, 8.5}, {-8.5, -8.5}, {8.5, -8.5}, {8.5, 8.5}, {-8.5, 8.5}});
  ASSERT_GT(data.keyframes.size(), 255u);
  const Pose2 map_from_world = data.odometry.begin()->second * data.truth.begin()->second.Inverse();
  const auto truth_in_map = [&](NodeId id) { return map_from_world * data.truth.at(id); };
  const NodeId away = 40;     // the restored graph's newest keyframe, 10.7 m west of the dock
  const NodeId rejoin = 241;  // where the robot is put back, 0.13 m from the dock
  const NodeId last = 252;    // after the turn there, 1.2 m west of it (short of the anchors)
  ASSERT_LT(std::hypot(data.truth.at(rejoin).x - data.truth.at(0).x, data.truth.at(rejoin).y - data.truth.at(0).y),
            0.3);
  struct Result {
    BackendStats stats;
    double error_m = 0;  // of the last keyframe, against the truth
    bool rejoin_factor = false;
  };
  const auto run = [&](int relocalize_keyframes) {
    BackendOptions bo;
    bo.relocalize_keyframes = relocalize_keyframes;
    Backend backend{bo};
    for (const KeyframeInput& in : data.keyframes) {
      if (in.id > away) break;
      backend.AddKeyframe(in);
    }
    backend.Optimize();
    // Two regions, as the region manager would complete them (the map frame is the dock's): 3.5 m west
    // of the dock and more with two anchors, then the dock's, with none of its own: its keyframes hang
    // on the first region's anchors, 3.5 m and more away (as on the home, seed 3: 1.9-4.8 m).
    std::vector<NodeId> anchors;
    backend.MarginalizeRegion(-20, -20, -3.5, 20, 2, &anchors);
    backend.MarginalizeRegion(-3.5, -20, 20, 20, 0, nullptr, {anchors.begin(), anchors.end()});
    for (const auto& [id, n] : backend.graph().nodes()) {
      EXPECT_GT(std::hypot(n.pose.x - truth_in_map(0).x, n.pose.y - truth_in_map(0).y), 3.0) << id;
    }
    // Put back 0.3 m and 3 degrees off (the truth in the map frame, moved), the keyframes in between lost.
    const Pose2 believed = truth_in_map(rejoin) * Pose2{0.1, 0.28, 0.05};
    backend.Rejoin(believed, data.odometry.at(rejoin), Eigen::Vector3d(44.4, 44.4, 44.4).asDiagonal());
    NodeId nearest = 0;
    for (const KeyframeInput& in : data.keyframes) {
      if (in.id < rejoin || in.id > last) continue;
      KeyframeInput k = in;
      if (k.id == rejoin) k.has_edge = false;  // its predecessor never reached this back end
      backend.AddKeyframe(k);
      if (k.id == rejoin) {
        for (const auto& f : backend.graph().relatives()) {
          if (f.to == rejoin && f.kind == FactorKind::kLoopClosure) nearest = f.from;
        }
        EXPECT_NE(nearest, 0u) << "the rejoin's factor";
      }
    }
    backend.Optimize();
    Result r;
    r.stats = backend.stats();
    const Pose2 e = Between(truth_in_map(last), backend.graph().node(last).pose);
    r.error_m = std::hypot(e.x, e.y);
    for (const auto& f : backend.graph().relatives()) {
      r.rejoin_factor |= f.from == nearest && f.to == rejoin && f.kind == FactorKind::kLoopClosure;
    }
    std::printf(
        "relocalize_keyframes %d: %lu closures (%lu to marginalized keyframes), %lu relocalizations, "
        "last keyframe %.3f m off, rejoin factor %s\n",
        relocalize_keyframes, static_cast<unsigned long>(r.stats.closures_accepted),
        static_cast<unsigned long>(r.stats.closures_marginalized), static_cast<unsigned long>(r.stats.relocalizations),
        r.error_m, r.rejoin_factor ? "kept" : "dropped");
    return r;
  };
  const Result on = run(30), off = run(0);
  EXPECT_GE(on.stats.closures_marginalized, 1u);
  EXPECT_EQ(on.stats.relocalizations, 1u);
  EXPECT_FALSE(on.rejoin_factor);
  EXPECT_LT(on.error_m, 0.08);
  EXPECT_EQ(off.stats.closures_marginalized, 0u);
  EXPECT_EQ(off.stats.relocalizations, 0u);
  EXPECT_TRUE(off.rejoin_factor);
  EXPECT_GT(off.error_m, 0.15);
}

}  // namespace
}  // namespace ralc::pose_graph
