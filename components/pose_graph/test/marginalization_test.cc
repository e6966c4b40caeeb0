#include "components/pose_graph/core/marginalization.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "components/pose_graph/core/optimizer.h"

namespace ralc::pose_graph {
namespace {

RelativeFactor Odo(NodeId a, NodeId b, Pose2 z, const Eigen::Matrix3d& sigma) {
  RelativeFactor f;
  f.from = a;
  f.to = b;
  f.measurement = z;
  f.information = sigma.inverse();
  return f;
}

TEST(Marginalization, MiddleOfAChainBecomesTheComposedPoseWithThePropagatedCovariance) {
  const Eigen::Matrix3d sigma = Eigen::Vector3d(0.01, 0.02, 0.003).asDiagonal();
  const Pose2 z01{1.0, 0.2, 0.4}, z12{0.8, -0.1, -0.7};
  PoseGraph g;
  g.AddNode(0, {0, 0, 0});
  g.AddNode(1, z01);
  g.AddNode(2, z01 * z12);
  g.AddRelative(Odo(0, 1, z01, sigma));
  g.AddRelative(Odo(1, 2, z12, sigma));
  // The reference: the covariance of node 2 with node 0 held fixed (the relative pose 0 -> 2).
  const auto cov = ComputeCovariances(g, CovarianceQuery{{2}, {}});
  ASSERT_TRUE(cov.ok);

  const MarginalTarget t = ComputeMarginalTarget(g, {1});
  ASSERT_EQ(t.blanket, (std::vector<NodeId>{0, 2}));
  const auto factors = RecoverTreeFactors(t, {{0, 2}});
  ASSERT_EQ(factors.size(), 1u);
  const Pose2 composed = z01 * z12;
  EXPECT_NEAR(factors[0].measurement.x, composed.x, 1e-12);
  EXPECT_NEAR(factors[0].measurement.y, composed.y, 1e-12);
  EXPECT_NEAR(factors[0].measurement.theta, composed.theta, 1e-12);
  EXPECT_EQ(factors[0].kind, FactorKind::kMarginal);
  // The factor's information lives in its error's frame (rotated by theta_0 + theta_z, as in g2o); the
  // covariance from the optimizer is in the map frame.
  const double phi = composed.theta;
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
  rot.topLeftCorner<2, 2>() << std::cos(phi), std::sin(phi), -std::sin(phi), std::cos(phi);
  const Eigen::Matrix3d expected = rot * cov.marginals.at(2) * rot.transpose();
  const Eigen::Matrix3d recovered_cov = factors[0].information.inverse();
  EXPECT_TRUE(recovered_cov.isApprox(expected, 1e-8)) << recovered_cov << "\nvs\n" << expected;
  // A tree over two nodes is exact.
  EXPECT_NEAR(GaussianKld(t.information, ImpliedInformation(t, factors)), 0.0, 1e-9);
  // The target keeps the gauge: rank 3 of 6.
  Eigen::FullPivLU<Eigen::MatrixXd> lu(t.information);
  lu.setThreshold(1e-9);
  EXPECT_EQ(lu.rank(), 3);
}

TEST(Marginalization, ATreeApproximatesALoopyCliqueWithSmallPositiveKld) {
  const Eigen::Matrix3d sigma = Eigen::Vector3d(0.01, 0.01, 0.002).asDiagonal();
  PoseGraph g;
  const Pose2 corners[4] = {{0, 0, 0}, {2, 0, M_PI / 2}, {2, 2, M_PI}, {0, 2, -M_PI / 2}};
  for (NodeId i = 0; i < 4; ++i) g.AddNode(i, corners[i]);
  g.AddNode(4, {1, 1, 0.3});
  for (NodeId i = 0; i < 4; ++i) {
    g.AddRelative(Odo(i, (i + 1) % 4, Between(corners[i], corners[(i + 1) % 4]), sigma));
    g.AddRelative(Odo(4, i, Between(g.node(4).pose, corners[i]), sigma));  // the centre sees every corner
  }
  const MarginalTarget t = ComputeMarginalTarget(g, {4});
  ASSERT_EQ(t.blanket.size(), 4u);
  const auto tree = RecoverTreeFactors(t, {{0, 1}, {1, 2}, {2, 3}});
  const double kld = GaussianKld(t.information, ImpliedInformation(t, tree));
  EXPECT_GT(kld, 1e-6) << "a tree cannot express the clique exactly";
  EXPECT_LT(kld, 5.0);
  // The exact target against itself.
  EXPECT_NEAR(GaussianKld(t.information, t.information), 0.0, 1e-9);
}

TEST(Marginalization, RejectsMissingAndUnconstrainedNodes) {
  PoseGraph g;
  g.AddNode(0, {0, 0, 0});
  g.AddNode(1, {1, 0, 0});
  g.AddNode(7, {5, 5, 0});  // no factor at all
  g.AddRelative(Odo(0, 1, {1, 0, 0}, Eigen::Matrix3d::Identity()));
  EXPECT_THROW(ComputeMarginalTarget(g, {9}), std::invalid_argument);
  EXPECT_THROW(ComputeMarginalTarget(g, {7}), std::invalid_argument);
}

}  // namespace
}  // namespace ralc::pose_graph
