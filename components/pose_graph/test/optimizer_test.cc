#include "components/pose_graph/core/optimizer.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <filesystem>

#include "components/pose_graph/core/initialization.h"
#include "components/pose_graph/core/io.h"
#include "tests/support/harness.h"

namespace ralc::pose_graph {
namespace {

RelativeFactor Edge(NodeId a, NodeId b, Pose2 z, double w = 100.0) {
  RelativeFactor f;
  f.from = a;
  f.to = b;
  f.measurement = z;
  f.information = Eigen::Matrix3d::Identity() * w;
  return f;
}

TEST(Optimizer, ConsistentTriangleConvergesToItsExactSolution) {
  PoseGraph g;
  g.AddNode(0, {0, 0, 0});
  g.AddNode(1, {0.8, 0.3, 0.2});  // perturbed
  g.AddNode(2, {0.9, 1.4, 1.0});
  g.AddRelative(Edge(0, 1, {1, 0, M_PI / 2}));
  g.AddRelative(Edge(1, 2, {1, 0, M_PI / 2}));
  g.AddRelative(Edge(0, 2, {1, 1, M_PI}));
  const auto r = Optimize(g);
  EXPECT_GT(r.chi2_initial, 1.0);
  EXPECT_LT(r.chi2_final, 1e-16);
  EXPECT_NEAR(g.node(1).pose.x, 1, 1e-8);
  EXPECT_NEAR(g.node(1).pose.y, 0, 1e-8);
  EXPECT_NEAR(g.node(2).pose.x, 1, 1e-8);
  EXPECT_NEAR(g.node(2).pose.y, 1, 1e-8);
  EXPECT_NEAR(std::abs(g.node(2).pose.theta), M_PI, 1e-8);
  EXPECT_EQ(g.node(0).pose.x, 0.0) << "the gauge anchor does not move";
  EXPECT_TRUE(r.converged) << r.message;
  EXPECT_LE(r.iterations, 10);
  EXPECT_GT(r.time_s, 0.0);
  EXPECT_GT(r.cpu_time_s, 0.0);
  EXPECT_LE(r.cpu_time_s, r.time_s + 1e-3) << "one thread's CPU time cannot exceed the wall time";
}

TEST(Optimizer, ConflictingMeasurementsMeetAtTheWeightedMean) {
  PoseGraph g;
  g.AddNode(0, {0, 0, 0});
  g.AddNode(1, {0, 0, 0});
  g.AddRelative(Edge(0, 1, {1, 0, 0}, 1.0));
  g.AddRelative(Edge(0, 1, {2, 0, 0}, 3.0));
  const auto r = Optimize(g);
  EXPECT_NEAR(g.node(1).pose.x, 1.75, 1e-5);  // stops at a relative cost change of 1e-7
  // chi2 = 1 * 0.75^2 + 3 * 0.25^2
  EXPECT_NEAR(r.chi2_final, 0.75, 1e-9);
}

TEST(Optimizer, PriorsSetTheGaugeAndFixedNodesStay) {
  PoseGraph g;
  g.AddNode(0, {5, 5, 1});
  g.AddNode(1, {0, 0, 0}, /*fixed=*/true);
  g.AddNode(2, {0, 0, 0});
  g.AddPrior(PriorFactor{0, {1, 2, 0.5}, Eigen::Matrix3d::Identity() * 1e4});
  g.AddRelative(Edge(0, 2, {1, 0, 0}));
  g.AddRelative(Edge(1, 2, {0, 0, 0}, 1e-6));
  Optimize(g);
  EXPECT_NEAR(g.node(0).pose.x, 1, 1e-3);
  EXPECT_NEAR(g.node(0).pose.theta, 0.5, 1e-3);
  EXPECT_NEAR(g.node(2).pose.x, 1 + std::cos(0.5), 1e-3);
  EXPECT_EQ(g.node(1).pose.x, 0.0);
}

TEST(Optimizer, RobustKernelLimitsAFalseLoopClosure) {
  // A straight chain with three true loop closures and one false one (3 m off), every loop closure under
  // the same kernel: the kernel decides how far the false one drags the end of the chain.
  auto build = [](RobustKernel k) {
    PoseGraph g;
    for (NodeId i = 0; i <= 10; ++i) g.AddNode(i, {static_cast<double>(i), 0, 0});
    for (NodeId i = 0; i < 10; ++i) g.AddRelative(Edge(i, i + 1, {1, 0, 0}));
    auto loop = [&](NodeId a, NodeId b, Pose2 z) {
      RelativeFactor f = Edge(a, b, z);
      f.kind = FactorKind::kLoopClosure;
      f.kernel = k;
      f.kernel_width = 1.0;
      g.AddRelative(f);
    };
    loop(0, 10, {10, 0, 0});
    loop(0, 5, {5, 0, 0});
    loop(5, 10, {5, 0, 0});
    loop(0, 10, {10, 3, 0});  // false
    Optimize(g);
    return std::abs(g.node(10).pose.y);
  };
  const double plain = build(RobustKernel::kNone), huber = build(RobustKernel::kHuber),
               cauchy = build(RobustKernel::kCauchy);
  EXPECT_GT(plain, 1.0);
  EXPECT_LT(huber, plain / 5);
  EXPECT_LT(cauchy, huber / 5);
}

TEST(Optimizer, WarmStartAfterAddingNodesTakesFewIterations) {
  PoseGraph g;
  g.AddNode(0, {0, 0, 0});
  for (NodeId i = 1; i < 50; ++i) {
    g.AddNode(i, {static_cast<double>(i) * 0.9, 0.1 * i, 0});
    g.AddRelative(Edge(i - 1, i, {1, 0, 0.05}));
  }
  Optimize(g);
  g.AddNode(50, g.node(49).pose * Pose2{1, 0, 0.05});
  g.AddRelative(Edge(49, 50, {1, 0, 0.05}));
  g.AddRelative(Edge(0, 50, g.node(0).pose.Inverse() * g.node(50).pose));
  const auto r = Optimize(g);
  EXPECT_LE(r.iterations, 3);
  EXPECT_LT(r.chi2_final, 1e-12);
}

TEST(Chordal, RecoversNoiseFreeLoopsExactly) {
  PoseGraph g;
  std::vector<Pose2> truth;
  Pose2 p{0, 0, 0};
  for (int i = 0; i < 40; ++i) {
    truth.push_back(p);
    p = p * Pose2{1.0, 0.0, 2 * M_PI / 40};
  }
  for (NodeId i = 0; i < 40; ++i) g.AddNode(i, i == 0 ? truth[0] : Pose2{});
  for (NodeId i = 0; i < 40; ++i) g.AddRelative(Edge(i, (i + 1) % 40, Between(truth[i], truth[(i + 1) % 40])));
  g.AddRelative(Edge(0, 20, Between(truth[0], truth[20])));
  ChordalInitialization(g);
  EXPECT_LT(g.Chi2(), 1e-12);
  EXPECT_NEAR(g.node(20).pose.x, truth[20].x, 1e-9);
  EXPECT_NEAR(g.node(33).pose.theta, truth[33].theta, 1e-9);
}

TEST(Initialization, SpanningTreeComposesOdometryForNodesWithoutVertices) {
  PoseGraph g;
  g.AddNode(0, {1, 1, M_PI / 2});
  g.AddNode(1, {});
  g.AddNode(2, {});
  g.AddRelative(Edge(0, 1, {1, 0, 0}));
  g.AddRelative(Edge(2, 1, {0, -1, 0}));  // 1 seen from 2
  SpanningTreeInitialization(g, {1, 2});
  EXPECT_NEAR(g.node(1).pose.x, 1, 1e-12);
  EXPECT_NEAR(g.node(1).pose.y, 2, 1e-12);
  EXPECT_NEAR(g.node(2).pose.x, 0, 1e-12);  // (1, 2, pi/2) * (0, -1, 0)^-1
  EXPECT_NEAR(g.node(2).pose.y, 2, 1e-12);
  EXPECT_NEAR(g.Chi2(), 0.0, 1e-20);
}

// The public datasets (L. Carlone's collection; see ../shared/data/README.md): from our chordal
// initialization, the final chi2 is within 0.1% of the reference.
TEST(Datasets, FinalChi2WithinATenthOfAPercentOfTheReference) {
  const std::string dir = ralc::testing::SourceDir() + "/../shared/data/posegraphs";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << "shared data not found at " << dir;
  const std::pair<const char*, double> references[] = {{"input_M3500_g2o.g2o", 137.91},
                                                       {"input_INTEL_g2o.g2o", 215.84},
                                                       {"input_MITb_g2o.g2o", 41.16},
                                                       {"CSAIL_P_toro.graph", 38.96}};
  for (const auto& [file, reference] : references) {
    SCOPED_TRACE(file);
    LoadedGraph g = ReadGraphFile(dir + "/" + file);
    ChordalInitialization(g.graph);
    const auto r = Optimize(g.graph);
    EXPECT_NEAR(r.chi2_final, reference, reference * 1e-3)
        << "initial " << r.chi2_initial << ", " << r.iterations << " iterations, " << r.message;
  }
}

}  // namespace
}  // namespace ralc::pose_graph

namespace ralc::pose_graph {
namespace {

TEST(Covariance, ChainMarginalsAreThePropagatedOdometryCovariance) {
  const Eigen::Matrix3d sigma_z = Eigen::Vector3d(0.01, 0.02, 0.005).asDiagonal();
  PoseGraph g;
  g.AddNode(0, {0, 0, 0});
  g.AddNode(1, {1, 0, 0});
  g.AddNode(2, {2, 0, 0});
  RelativeFactor f;
  f.measurement = {1, 0, 0};
  f.information = sigma_z.inverse();
  f.from = 0;
  f.to = 1;
  g.AddRelative(f);
  f.from = 1;
  f.to = 2;
  g.AddRelative(f);
  const auto c = ComputeCovariances(g, CovarianceQuery{{0, 1, 2}, {{1, 2}}});
  ASSERT_TRUE(c.ok);
  EXPECT_TRUE(c.marginals.at(0).isZero()) << "the anchor is the gauge";
  EXPECT_TRUE(c.marginals.at(1).isApprox(sigma_z, 1e-9)) << c.marginals.at(1);
  // x2 = x1 (+) z: J1 = [[1, 0, 0], [0, 1, 1], [0, 0, 1]] at theta = 0, z = (1, 0, 0).
  Eigen::Matrix3d J1;
  J1 << 1, 0, 0, 0, 1, 1, 0, 0, 1;
  const Eigen::Matrix3d sigma2 = J1 * sigma_z * J1.transpose() + sigma_z;
  EXPECT_TRUE(c.marginals.at(2).isApprox(sigma2, 1e-9)) << c.marginals.at(2);
  const auto& joint = c.joints.at({1, 2});
  const Eigen::Matrix3d cross = joint.topRightCorner<3, 3>(), lower = joint.bottomRightCorner<3, 3>();
  EXPECT_TRUE(cross.isApprox(sigma_z * J1.transpose(), 1e-9)) << joint;
  EXPECT_TRUE(lower.isApprox(sigma2, 1e-9));
}

TEST(Covariance, JointMarginalsOnM3500ArePositiveDefinite) {
  const std::string file = ralc::testing::SourceDir() + "/../shared/data/posegraphs/input_M3500_g2o.g2o";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "shared data not found: " << file;
  LoadedGraph g = ReadGraphFile(file);
  ChordalInitialization(g.graph);
  Optimize(g.graph);
  const auto c = ComputeCovariances(g.graph, CovarianceQuery{{3499, 1750}, {{3499, 100}}});
  ASSERT_TRUE(c.ok);
  EXPECT_GT(c.marginals.at(3499).determinant(), 0.0);
  EXPECT_LT(c.time_s, 30.0);
  const auto& j = c.joints.at({3499, 100});
  EXPECT_TRUE(j.isApprox(j.transpose(), 1e-9));
  EXPECT_GT(j.determinant(), 0.0) << "a joint marginal is positive definite";
}

}  // namespace
}  // namespace ralc::pose_graph
