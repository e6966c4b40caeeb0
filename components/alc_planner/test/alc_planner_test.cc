#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <vector>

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
