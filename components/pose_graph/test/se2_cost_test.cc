#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include "components/pose_graph/core/relative_pose_cost.h"

namespace ralc::pose_graph {
namespace {

struct Case {
  const char* name;
  Pose2 i, j, z;
  Eigen::Matrix3d info;
};

Eigen::Matrix3d Info(double xx, double xy, double yy, double tt, double xt, double yt) {
  Eigen::Matrix3d m;
  m << xx, xy, xt, xy, yy, yt, xt, yt, tt;
  return m;
}

TEST(Se2, ComposeInverseBetween) {
  const Pose2 a{1, 2, 0.5}, b{-0.3, 0.7, -1.2};
  const Pose2 ab = a * b;
  const Pose2 back = Between(a, ab);
  EXPECT_NEAR(back.x, b.x, 1e-12);
  EXPECT_NEAR(back.y, b.y, 1e-12);
  EXPECT_NEAR(back.theta, b.theta, 1e-12);
  const Pose2 id = a * a.Inverse();
  EXPECT_NEAR(id.x, 0, 1e-12);
  EXPECT_NEAR(id.theta, 0, 1e-12);
  EXPECT_NEAR(WrapAngle(3 * M_PI), -M_PI, 1e-12);
  EXPECT_NEAR(WrapAngle(-0.1), -0.1, 1e-15);
}

TEST(RelativePoseCost, AnalyticJacobiansMatchAutomaticDifferentiation) {
  const Case cases[] = {
      {"identity", {0, 0, 0}, {0, 0, 0}, {0, 0, 0}, Eigen::Matrix3d::Identity()},
      {"straight odometry", {1, 2, 0.1}, {2, 2.1, 0.12}, {1.0, 0.0, 0.0}, Info(100, 0, 100, 1000, 0, 0)},
      {"turned, correlated info", {-3, 4, 2.5}, {-3.5, 5, -2.9}, {0.4, 1.1, 0.9}, Info(44.7, 3, 30, 500, 2, -1)},
      {"angle across pi", {0, 0, 3.1}, {-1, 0.1, -3.1}, {1.0, 0.0, 0.05}, Info(10, 0, 10, 10, 0, 0)},
      {"large loop closure error", {10, -5, -1.0}, {0, 0, 1.5}, {2, 3, 0.3}, Info(1, 0.2, 2, 5, 0.1, 0.3)},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    RelativePoseCost analytic(c.z, c.info);
    ceres::AutoDiffCostFunction<RelativePoseAutoDiff, 3, 3, 3> autodiff(new RelativePoseAutoDiff(c.z, c.info));
    const double pi[3] = {c.i.x, c.i.y, c.i.theta}, pj[3] = {c.j.x, c.j.y, c.j.theta};
    const double* params[2] = {pi, pj};
    double ra[3], rd[3], ja0[9], ja1[9], jd0[9], jd1[9];
    double* ja[2] = {ja0, ja1};
    double* jd[2] = {jd0, jd1};
    ASSERT_TRUE(analytic.Evaluate(params, ra, ja));
    ASSERT_TRUE(autodiff.Evaluate(params, rd, jd));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(ra[k], rd[k], 1e-9);
    for (int k = 0; k < 9; ++k) {
      EXPECT_NEAR(ja0[k], jd0[k], 1e-9) << "d/d pose_i entry " << k;
      EXPECT_NEAR(ja1[k], jd1[k], 1e-9) << "d/d pose_j entry " << k;
    }
    // And the residual is the whitened RelativeError: r^T r = e^T Omega e.
    const Eigen::Vector3d e = RelativeError(c.i, c.j, c.z);
    EXPECT_NEAR(Eigen::Vector3d(ra[0], ra[1], ra[2]).squaredNorm(), e.dot(c.info * e), 1e-9);
  }
}

TEST(RelativePoseCost, JacobiansMatchFiniteDifferences) {
  const Pose2 z{0.4, 1.1, 0.9};
  const Eigen::Matrix3d info = Info(44.7, 3, 30, 500, 2, -1);
  RelativePoseCost cost(z, info);
  double pi[3] = {-3, 4, 2.5}, pj[3] = {-3.5, 5, -2.0};
  const double* params[2] = {pi, pj};
  double r0[3], j0[9], j1[9];
  double* jac[2] = {j0, j1};
  cost.Evaluate(params, r0, jac);
  const double h = 1e-6;
  for (int block = 0; block < 2; ++block) {
    for (int k = 0; k < 3; ++k) {
      double* p = block == 0 ? pi : pj;
      const double saved = p[k];
      p[k] = saved + h;
      double rp[3];
      cost.Evaluate(params, rp, nullptr);
      p[k] = saved - h;
      double rm[3];
      cost.Evaluate(params, rm, nullptr);
      p[k] = saved;
      for (int r = 0; r < 3; ++r) {
        const double fd = (rp[r] - rm[r]) / (2 * h);
        EXPECT_NEAR((block == 0 ? j0 : j1)[r * 3 + k], fd, 1e-5) << "block " << block << " r " << r << " k " << k;
      }
    }
  }
}

TEST(DenseMarginalCost, JacobiansMatchNumericDifferentiation) {
  // Three nodes, a full-rank random whitening: every block of the analytic Jacobian is exercised.
  const std::vector<Pose2> z = {{1, 2, 0.3}, {0.5, -1, 2.9}, {-2, 0.7, -1.2}};
  Eigen::MatrixXd s = Eigen::MatrixXd::Random(8, 9);  // 8 of 9 rows: a rank-reduced factor too
  DenseMarginalCost cost(z, s);
  ASSERT_EQ(cost.num_residuals(), 8);
  ASSERT_EQ(cost.parameter_block_sizes().size(), 3u);
  double p0[3] = {1.2, 1.8, 0.5}, p1[3] = {2.0, 0.1, -2.9}, p2[3] = {-0.4, 3.0, 1.0};
  const double* params[3] = {p0, p1, p2};
  ceres::NumericDiffOptions options;
  const std::vector<const ceres::Manifold*>* euclidean = nullptr;
  ceres::GradientChecker checker(&cost, euclidean, options);
  ceres::GradientChecker::ProbeResults results;
  EXPECT_TRUE(checker.Probe(params, 1e-7, &results)) << results.error_log;
  // At the measurements the residual vanishes.
  const double q0[3] = {1, 2, 0.3};
  const Pose2 a = Pose2{1, 2, 0.3} * z[1], b = Pose2{1, 2, 0.3} * z[2];
  const double q1[3] = {a.x, a.y, a.theta}, q2[3] = {b.x, b.y, b.theta};
  const double* at[3] = {q0, q1, q2};
  double r[8];
  cost.Evaluate(at, r, nullptr);
  EXPECT_LT(Eigen::Map<Eigen::VectorXd>(r, 8).norm(), 1e-12);
}

}  // namespace
}  // namespace ralc::pose_graph
