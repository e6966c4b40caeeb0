#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

#include "components/alc_planner/core/candidates.h"
#include "components/alc_planner/core/uncertainty.h"

namespace ralc::alc_planner {
namespace {

using pose_graph::Between;
using pose_graph::LinearizeRelative;

// A linearized pose graph: a chain of poses with odometry factors and a tight prior on the first.
struct Chain {
  std::vector<Pose2> poses;
  Eigen::MatrixXd info;  // 3n x 3n

  explicit Chain(int n) : info(Eigen::MatrixXd::Zero(3 * n, 3 * n)) {
    for (int i = 0; i < n; ++i) poses.push_back(Pose2{1.0 * i, 0.3 * std::sin(i), 0.25 * i});
    info.block<3, 3>(0, 0) += 1e6 * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d odo = Eigen::Vector3d(1 / (0.02 * 0.02), 1 / (0.02 * 0.02), 1 / (0.01 * 0.01)).asDiagonal();
    for (int i = 0; i + 1 < n; ++i) AddFactor(i, i + 1, odo);
  }
  void AddFactor(int a, int b, const Eigen::Matrix3d& omega) {
    const auto l = LinearizeRelative(poses[a], poses[b], Between(poses[a], poses[b]));
    info.block<3, 3>(3 * a, 3 * a) += l.Ji.transpose() * omega * l.Ji;
    info.block<3, 3>(3 * a, 3 * b) += l.Ji.transpose() * omega * l.Jj;
    info.block<3, 3>(3 * b, 3 * a) += l.Jj.transpose() * omega * l.Ji;
    info.block<3, 3>(3 * b, 3 * b) += l.Jj.transpose() * omega * l.Jj;
  }
  Eigen::Matrix<double, 6, 6> Joint(int r, int t) const {
    const Eigen::MatrixXd cov = info.inverse();
    Eigen::Matrix<double, 6, 6> j;
    j.block<3, 3>(0, 0) = cov.block<3, 3>(3 * r, 3 * r);
    j.block<3, 3>(0, 3) = cov.block<3, 3>(3 * r, 3 * t);
    j.block<3, 3>(3, 0) = cov.block<3, 3>(3 * t, 3 * r);
    j.block<3, 3>(3, 3) = cov.block<3, 3>(3 * t, 3 * t);
    return j;
  }
};

TEST(UncertaintyReduction, TheClosedFormEqualsTheRatioAfterReSolvingWithTheClosure) {
  Chain g(12);
  const int r = 11, t = 1;
  const Eigen::Matrix3d R = Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 0.02 * 0.02).asDiagonal();
  const Eigen::Matrix<double, 6, 6> before = g.Joint(r, t);
  const UncertaintyReduction u = ComputeUncertaintyReduction(g.poses[r], g.poses[t], before, R);
  // The graph re-solved with the closure added (its measurement at the current estimate: the optimum
  // does not move, the information grows by H^T R^-1 H).
  Chain with = g;
  with.AddFactor(r, t, R.inverse());
  const Eigen::Matrix<double, 6, 6> after = with.Joint(r, t);
  const double resolved = before.determinant() / after.determinant();
  EXPECT_GT(u.ratio, 10.0) << "11 odometry steps of drift: a closure pays";
  EXPECT_NEAR(u.ratio / resolved, 1.0, 1e-6) << u.ratio << " vs " << resolved;
  EXPECT_NEAR(u.log_ratio, std::log(resolved), 1e-6);
}

TEST(UncertaintyReduction, GrowsWithTheDriftBetweenThePosesAndShrinksWithTheClosureNoise) {
  Chain g(12);
  const Eigen::Matrix3d R = Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 0.02 * 0.02).asDiagonal();
  double last = 0;
  for (int t = 10; t >= 0; --t) {  // farther back along the chain: more drift between them
    const double l = ComputeUncertaintyReduction(g.poses[11], g.poses[t], g.Joint(11, t), R).log_ratio;
    EXPECT_GT(l, last) << t;
    last = l;
  }
  const double tight = ComputeUncertaintyReduction(g.poses[11], g.poses[0], g.Joint(11, 0), R).log_ratio;
  const double loose = ComputeUncertaintyReduction(g.poses[11], g.poses[0], g.Joint(11, 0), 100 * R).log_ratio;
  EXPECT_GT(tight, loose);
  EXPECT_GT(loose, 0.0) << "any closure reduces the uncertainty: Delta U > 1";
  EXPECT_THROW(ComputeUncertaintyReduction(g.poses[11], g.poses[0], g.Joint(11, 0), Eigen::Matrix3d::Zero()),
               std::invalid_argument);
}

}  // namespace
}  // namespace ralc::alc_planner

namespace ralc::alc_planner {
namespace {

TEST(AlcCandidates, GroupFeatureRichKeyframesByPlaceAndHeading) {
  std::vector<KeyframeInfo> kf;
  // Near the origin facing east: four rich keyframes (the richest, id 3, seeds the group).
  kf.push_back({1, Pose2{0.0, 0.0, 0.0}, 30});
  kf.push_back({2, Pose2{0.3, 0.1, 0.1}, 25});
  kf.push_back({3, Pose2{0.5, -0.2, -0.1}, 60});
  kf.push_back({4, Pose2{0.8, 0.0, 0.2}, 40});
  // The same place facing west: a place of its own for a forward camera.
  kf.push_back({5, Pose2{0.2, 0.0, 3.1}, 35});
  kf.push_back({6, Pose2{0.4, 0.1, -3.1}, 35});
  kf.push_back({7, Pose2{0.1, 0.2, 3.0}, 30});
  // Elsewhere: two rich keyframes only (too few), and poor ones (too few features).
  kf.push_back({8, Pose2{5.0, 0.0, 0.0}, 50});
  kf.push_back({9, Pose2{5.2, 0.0, 0.0}, 50});
  for (std::uint64_t i = 10; i < 15; ++i) kf.push_back({i, Pose2{-4.0, 0.1 * i, 0.0}, 5});
  const auto c = BuildCandidates(kf, CandidateOptions{});
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c[0].keyframe_id, 3u);
  EXPECT_EQ(c[0].members.size(), 4u);
  EXPECT_DOUBLE_EQ(c[0].richness, (30 + 25 + 60 + 40) / 4.0);
  EXPECT_EQ(c[1].members.size(), 3u);
  EXPECT_NEAR(std::abs(c[1].pose.theta), 3.1, 0.11);
}

TEST(AlcTarget, TradesUncertaintyReductionAgainstTravelAndSkipsWhatItCannotUse) {
  // Four candidates; the robot at the origin. Joint covariances: robot and candidate uncorrelated, the
  // candidate's uncertainty growing with its sigma (an old, drifted place has a larger one).
  const Pose2 robot{0, 0, 0};
  std::vector<Candidate> cands(5);
  cands[0] = {10, Pose2{3, 0, 0}, {10}, 40};    // near, moderately uncertain
  cands[1] = {11, Pose2{12, 0, 0}, {11}, 40};   // far, very uncertain
  cands[2] = {12, Pose2{0, 4, 0}, {12}, 40};    // unreachable
  cands[3] = {13, Pose2{0.3, 0, 0}, {13}, 40};  // where the robot is
  cands[4] = {14, Pose2{-6, 0, 0}, {14}, 40};   // outside the region
  auto joint = [](std::uint64_t id) -> std::optional<Eigen::Matrix<double, 6, 6>> {
    const double s = id == 10 ? 0.15 : 0.5;
    Eigen::Matrix<double, 6, 6> j = Eigen::Matrix<double, 6, 6>::Zero();
    j.diagonal() << 1e-4, 1e-4, 1e-5, s * s, s * s, 0.1 * s * s;
    return j;
  };
  auto path = [](const Pose2& p) -> std::optional<double> {
    if (p.y > 3) return std::nullopt;
    return std::hypot(p.x, p.y) * 1.2;
  };
  auto inside = [](const Pose2& p) { return p.x > -5; };
  TargetOptions o;
  TargetChoice c = SelectTarget(cands, robot, joint, path, inside, o);
  ASSERT_TRUE(c.target);
  EXPECT_EQ(c.evaluated.size(), 2u);
  EXPECT_EQ(c.skipped.size(), 3u);
  EXPECT_EQ(c.target->candidate.keyframe_id, 11u) << "the far one reduces far more";
  EXPECT_TRUE(c.active);
  // Travel weighs more: the near one wins.
  o.distance_weight = 1.0;
  c = SelectTarget(cands, robot, joint, path, inside, o);
  ASSERT_TRUE(c.target);
  EXPECT_EQ(c.target->candidate.keyframe_id, 10u);
  // A threshold above the target's Delta U: a target, but the planner stays inactive.
  o.du_threshold = c.target->delta_u + 1;
  c = SelectTarget(cands, robot, joint, path, inside, o);
  EXPECT_FALSE(c.active);
  // The reasons say which and why.
  std::string all;
  for (const auto& s : c.skipped) all += s + "; ";
  EXPECT_NE(all.find("12: unreachable"), std::string::npos) << all;
  EXPECT_NE(all.find("13: the robot is there"), std::string::npos) << all;
  EXPECT_NE(all.find("14: outside the region"), std::string::npos) << all;
}

}  // namespace
}  // namespace ralc::alc_planner
