#include "components/pose_graph/core/marginalization.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>

#include "components/pose_graph/core/initialization.h"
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

// The loopy clique of the test above: a centre node that sees four corners joined in a ring.
PoseGraph Clique() {
  const Eigen::Matrix3d sigma = Eigen::Vector3d(0.01, 0.02, 0.002).asDiagonal();
  PoseGraph g;
  const Pose2 corners[4] = {{0, 0, 0}, {2, 0.1, M_PI / 2}, {2.2, 2, M_PI}, {0, 1.8, -M_PI / 2}};
  for (NodeId i = 0; i < 4; ++i) g.AddNode(i, corners[i]);
  g.AddNode(4, {1, 1, 0.3});
  for (NodeId i = 0; i < 4; ++i) {
    g.AddRelative(Odo(i, (i + 1) % 4, Between(corners[i], corners[(i + 1) % 4]), sigma));
    g.AddRelative(Odo(4, i, Between(g.node(4).pose, corners[i]), (1.0 + i) * sigma));
  }
  return g;
}

TEST(Marginalization, DenseTopologyIsExact) {
  const PoseGraph g = Clique();
  const MarginalTarget t = ComputeMarginalTarget(g, {4});
  const DenseFactor d = RecoverDenseFactor(t);
  EXPECT_EQ(d.nodes, t.blanket);
  EXPECT_EQ(d.sqrt_information.rows(), 9) << "12 error coordinates minus the 3 of the gauge";
  const Eigen::MatrixXd implied = ImpliedInformation(t, {}, {d});
  EXPECT_TRUE(implied.isApprox(t.information, 1e-8)) << implied - t.information;
  EXPECT_NEAR(GaussianKld(t.information, implied), 0.0, 1e-9);
}

TEST(Marginalization, ChowLiuTreeIsTheBestSpanningTreeAndItsKldHasTheClosedForm) {
  const PoseGraph g = Clique();
  const MarginalTarget t = ComputeMarginalTarget(g, {4});
  const auto clt = ChowLiuTree(t);
  ASSERT_EQ(clt.size(), 3u);
  const double kld = GaussianKld(t.information, ImpliedInformation(t, RecoverTreeFactors(t, clt)));
  EXPECT_GT(kld, 1e-6);
  EXPECT_LT(kld, 5.0);
  // All 16 spanning trees of K4 (3 of its 6 edges that connect the 4 nodes): none is closer.
  const std::vector<std::pair<NodeId, NodeId>> all = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
  int trees = 0;
  for (int mask = 0; mask < 64; ++mask) {
    if (__builtin_popcount(mask) != 3) continue;
    std::vector<std::pair<NodeId, NodeId>> edges;
    for (int e = 0; e < 6; ++e) {
      if (mask & (1 << e)) edges.push_back(all[e]);
    }
    PoseGraph check;
    for (NodeId i = 0; i < 4; ++i) check.AddNode(i, {});
    for (const auto& [a, b] : edges) check.AddRelative(Odo(a, b, {}, Eigen::Matrix3d::Identity()));
    if (ConnectedComponents(check).size() != 1) continue;
    ++trees;
    const double other = GaussianKld(t.information, ImpliedInformation(t, RecoverTreeFactors(t, edges)));
    EXPECT_GE(other, kld - 1e-9) << "tree mask " << mask;
  }
  EXPECT_EQ(trees, 16);
  // D_KL = 1/2 (sum_e ln det C_e - ln det Sigma), Sigma the covariance with the gauge at the first node.
  const Eigen::MatrixXd P = t.information.bottomRightCorner(9, 9);
  double sum = 0;
  for (const auto& f : RecoverTreeFactors(t, clt)) sum += std::log(f.information.inverse().determinant());
  EXPECT_NEAR(kld, 0.5 * (sum + std::log(P.determinant())), 1e-8);
}

// A ring of `n` poses with odometry and loop closures to the pose `span` back, noisy, optimized.
PoseGraph NoisyRing(int n, int span, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  const Eigen::Matrix3d sigma = Eigen::Vector3d(0.02 * 0.02, 0.02 * 0.02, 0.01 * 0.01).asDiagonal();
  std::vector<Pose2> truth;
  for (int k = 0; k < n; ++k) {
    const double a = 2 * M_PI * k / n;
    truth.push_back({5 * std::cos(a), 5 * std::sin(a), WrapAngle(a + M_PI / 2)});
  }
  PoseGraph g;
  for (int k = 0; k < n; ++k) g.AddNode(k, truth[k]);
  auto measure = [&](int a, int b) {
    const Pose2 z = Between(truth[a], truth[b]);
    return Pose2{z.x + 0.02 * noise(rng), z.y + 0.02 * noise(rng), WrapAngle(z.theta + 0.01 * noise(rng))};
  };
  for (int k = 0; k < n; ++k) g.AddRelative(Odo(k, (k + 1) % n, measure(k, (k + 1) % n), sigma));
  for (int k = span; k < n; k += 3) g.AddRelative(Odo(k - span, k, measure(k - span, k), sigma));
  ChordalInitialization(g);
  Optimize(g);
  return g;
}

TEST(Marginalization, DenseRewriteKeepsTheOptimumAndTheMarginalCovariances) {
  PoseGraph g = NoisyRing(40, 4, 3);
  std::set<NodeId> remove;
  for (NodeId k = 10; k < 22; ++k) remove.insert(k);
  const std::vector<NodeId> watch = {5, 9, 22, 30};
  const auto before = ComputeCovariances(g, CovarianceQuery{watch, {{9, 22}}});
  ASSERT_TRUE(before.ok);
  std::map<NodeId, Pose2> poses;
  for (const auto& [id, n] : g.nodes()) poses[id] = n.pose;
  const std::size_t factors = g.num_factors();

  // The marginal's linearized mean as measurements: exact to first order.
  MarginalizationOptions options;
  options.topology = MarginalTopology::kDense;
  options.mean = MarginalizationOptions::Mean::kLinearizedMean;
  PoseGraph at_estimate = g;
  const MarginalizationReport r = Marginalize(g, remove, options);
  EXPECT_EQ(r.removed, 12u);
  EXPECT_GE(r.blanket, 2u);
  EXPECT_EQ(r.factors_added, 1u);
  EXPECT_LT(r.kld, 1e-8);
  EXPECT_EQ(g.num_nodes(), 28u);
  EXPECT_EQ(g.num_factors(), factors - r.factors_removed + 1);
  for (const NodeId id : remove) EXPECT_FALSE(g.HasNode(id));

  // The current estimate as measurements ignores the pull of the rest of the graph on the blanket:
  // re-optimizing moves the kept nodes (here by up to 1.5 cm, with 30% of a 2 cm-noise ring removed at
  // once; on M3500 cell by cell it does better than the linearized mean, docs/benchmarks.md).
  MarginalizationOptions at_estimate_options{MarginalTopology::kDense};
  at_estimate_options.mean = MarginalizationOptions::Mean::kCurrentEstimate;
  Marginalize(at_estimate, remove, at_estimate_options);
  Optimize(at_estimate);
  double moved = 0;
  for (const auto& [id, n] : at_estimate.nodes()) {
    moved = std::max({moved, std::abs(n.pose.x - poses[id].x), std::abs(n.pose.y - poses[id].y)});
  }
  EXPECT_GT(moved, 1e-4);
  EXPECT_LT(moved, 0.03);

  // Re-optimizing moves nothing (the marginal's mean is where the full optimum put the blanket) ...
  Optimize(g);
  for (const auto& [id, n] : g.nodes()) {
    EXPECT_NEAR(n.pose.x, poses[id].x, 1e-5) << id;
    EXPECT_NEAR(n.pose.y, poses[id].y, 1e-5) << id;
    EXPECT_NEAR(n.pose.theta, poses[id].theta, 1e-6) << id;
  }
  // ... and the kept nodes' uncertainty is what it was, up to the move of the linearization point to the
  // marginal's mean (second order).
  const auto after = ComputeCovariances(g, CovarianceQuery{watch, {{9, 22}}});
  ASSERT_TRUE(after.ok);
  for (const NodeId id : watch) {
    EXPECT_TRUE(after.marginals.at(id).isApprox(before.marginals.at(id), 1e-2)) << id;
  }
  EXPECT_TRUE(after.joints.at({9, 22}).isApprox(before.joints.at({9, 22}), 1e-2));
}

TEST(Marginalization, DenseRewriteAtTheCurrentEstimateKeepsTheMarginalCovariancesExactly) {
  PoseGraph g = NoisyRing(40, 4, 3);
  std::set<NodeId> remove;
  for (NodeId k = 10; k < 22; ++k) remove.insert(k);
  const std::vector<NodeId> watch = {5, 9, 22, 30};
  const auto before = ComputeCovariances(g, CovarianceQuery{watch, {{9, 22}}});
  MarginalizationOptions options;
  options.topology = MarginalTopology::kDense;
  options.mean = MarginalizationOptions::Mean::kCurrentEstimate;  // where the covariances are computed
  EXPECT_LT(Marginalize(g, remove, options).kld, 1e-8);
  const auto after = ComputeCovariances(g, CovarianceQuery{watch, {{9, 22}}});
  ASSERT_TRUE(before.ok && after.ok);
  for (const NodeId id : watch) {
    EXPECT_TRUE(after.marginals.at(id).isApprox(before.marginals.at(id), 1e-6)) << id << "\n"
                                                                                << after.marginals.at(id) << "\nvs\n"
                                                                                << before.marginals.at(id);
  }
  EXPECT_TRUE(after.joints.at({9, 22}).isApprox(before.joints.at({9, 22}), 1e-6));
}

TEST(Marginalization, TreeRewriteIsCloseAndSparse) {
  PoseGraph g = NoisyRing(40, 4, 5);
  std::map<NodeId, Pose2> poses;
  for (const auto& [id, n] : g.nodes()) poses[id] = n.pose;
  std::set<NodeId> remove;
  for (NodeId k = 10; k < 22; ++k) remove.insert(k);
  const MarginalizationReport r = Marginalize(g, remove);
  EXPECT_EQ(r.factors_added, r.blanket - 1) << "a spanning tree over the blanket";
  EXPECT_GT(r.kld, 0.0);
  EXPECT_LT(r.kld, 1.0);
  for (const auto& f : g.relatives()) {
    if (f.kind == FactorKind::kMarginal) {
      EXPECT_TRUE(IsSymmetricPositiveDefinite(f.information));
    }
  }
  Optimize(g);
  for (const auto& [id, n] : g.nodes()) {
    EXPECT_NEAR(n.pose.x, poses[id].x, 0.02) << id;
    EXPECT_NEAR(n.pose.y, poses[id].y, 0.02) << id;
  }
}

TEST(Marginalization, TheMarginalsMeanIsNotTheCurrentEstimate) {
  // Away from the optimum the marginal's mean is not the current estimate: with the linearized mean (one
  // Gauss-Newton step) or the local optimum as the dense factor's measurements the reduced graph optimizes
  // to the full graph's optimum; with the current estimate it does not.
  for (const auto mean : {MarginalizationOptions::Mean::kLinearizedMean, MarginalizationOptions::Mean::kLocalOptimum,
                          MarginalizationOptions::Mean::kCurrentEstimate}) {
    PoseGraph full = NoisyRing(30, 3, 11);
    PoseGraph g = full;
    for (auto& [id, n] : g.mutable_nodes()) n.pose.x += 0.05 * std::sin(1.7 * static_cast<double>(id));
    std::set<NodeId> remove;
    for (NodeId k = 5; k < 12; ++k) remove.insert(k);
    MarginalizationOptions options;
    options.topology = MarginalTopology::kDense;
    options.mean = mean;
    const auto r = Marginalize(g, remove, options);
    EXPECT_EQ(r.local_iterations > 0, mean == MarginalizationOptions::Mean::kLocalOptimum);
    Optimize(g);
    double worst = 0;
    for (const auto& [id, n] : g.nodes()) {
      worst = std::max({worst, std::abs(n.pose.x - full.node(id).pose.x), std::abs(n.pose.y - full.node(id).pose.y)});
    }
    if (mean == MarginalizationOptions::Mean::kCurrentEstimate) {
      EXPECT_GT(worst, 5e-3);
    } else {
      EXPECT_LT(worst, 2e-3) << static_cast<int>(mean);
    }
  }
}

TEST(Marginalization, SingleNodeBlanketAndWholeComponents) {
  // A dangling chain 2-3-4 off node 1: removing 2..4 leaves node 1 alone in the blanket: nothing to add.
  PoseGraph g;
  for (NodeId k = 0; k < 5; ++k) g.AddNode(k, {static_cast<double>(k), 0, 0});
  for (NodeId k = 0; k < 4; ++k) g.AddRelative(Odo(k, k + 1, {1, 0, 0}, Eigen::Matrix3d::Identity() * 0.01));
  const auto r = Marginalize(g, {2, 3, 4});
  EXPECT_EQ(r.blanket, 1u);
  EXPECT_EQ(r.factors_added, 0u);
  EXPECT_EQ(g.num_nodes(), 2u);
  EXPECT_EQ(g.num_factors(), 1u);
  // With a prior among the removed, its absolute information reaches node 1 as a prior.
  PoseGraph p;
  for (NodeId k = 0; k < 3; ++k) p.AddNode(k, {static_cast<double>(k), 0, 0});
  p.AddRelative(Odo(0, 1, {1, 0, 0}, Eigen::Matrix3d::Identity() * 0.01));
  p.AddRelative(Odo(1, 2, {1, 0, 0}, Eigen::Matrix3d::Identity() * 0.01));
  p.AddPrior(PriorFactor{2, {2, 0, 0}, Eigen::Matrix3d::Identity() * 100});
  const auto rp = Marginalize(p, {2});
  EXPECT_EQ(rp.factors_added, 1u);
  ASSERT_EQ(p.priors().size(), 1u);
  EXPECT_EQ(p.priors()[0].node, 1u);
  // Fixed and missing nodes are refused.
  PoseGraph f = Clique();
  f.node(4).fixed = true;
  EXPECT_THROW(Marginalize(f, {4}), std::invalid_argument);
  EXPECT_THROW(Marginalize(f, {42}), std::invalid_argument);
}

TEST(Marginalization, MarginalizingTwiceComposesDenseFactors) {
  // The second region's blanket includes nodes of the first's dense factor: it is linearized and replaced.
  PoseGraph g = NoisyRing(36, 3, 21);
  std::map<NodeId, Pose2> poses;
  for (const auto& [id, n] : g.nodes()) poses[id] = n.pose;
  MarginalizationOptions options;
  options.topology = MarginalTopology::kDense;
  std::set<NodeId> first, second;
  for (NodeId k = 4; k < 12; ++k) first.insert(k);
  for (NodeId k = 12; k < 20; ++k) second.insert(k);
  EXPECT_LT(Marginalize(g, first, options).kld, 1e-8);
  EXPECT_LT(Marginalize(g, second, options).kld, 1e-8);
  Optimize(g);
  for (const auto& [id, n] : g.nodes()) {
    EXPECT_NEAR(n.pose.x, poses[id].x, 1e-4) << id;
    EXPECT_NEAR(n.pose.y, poses[id].y, 1e-4) << id;
  }
  // chordal initialization works through dense factors
  PoseGraph again = g;
  ChordalInitialization(again);
  Optimize(again);
  EXPECT_NEAR(again.Chi2(), g.Chi2(), 1e-4 * std::max(1.0, g.Chi2()));  // the optimizer stops at 1e-5
}

TEST(Marginalization, AnchorsSpreadOutAndPreferFeatures) {
  PoseGraph g;
  // A 5 m corridor: nodes every 0.5 m.
  std::vector<NodeId> region;
  for (NodeId k = 0; k <= 10; ++k) {
    g.AddNode(k, {0.5 * static_cast<double>(k), 0, 0});
    region.push_back(k);
  }
  // Without features the two anchors are the two ends.
  EXPECT_EQ(SelectAnchors(g, region, {}, 2), (std::vector<NodeId>{0, 10}));
  // Rich in features near one end: the pick moves there.
  EXPECT_EQ(SelectAnchors(g, region, {{1, 200}, {10, 5}, {0, 5}}, 2).front(), 1u);
  EXPECT_EQ(SelectAnchors(g, region, {}, 3).size(), 3u);
  EXPECT_EQ(SelectAnchors(g, region, {}, 30).size(), 11u);
  EXPECT_TRUE(SelectAnchors(g, region, {}, 0).empty());
  EXPECT_EQ(SelectAnchors(g, {3, 99}, {}, 1), (std::vector<NodeId>{3}));
}

}  // namespace
}  // namespace ralc::pose_graph
