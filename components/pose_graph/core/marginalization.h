#pragma once

// Keyframe marginalization (Mazuran et al., "Nonlinear factor recovery for long-term SLAM", IJRR 2016;
// Carlevaris-Bianco et al., "Generic node removal for factor-graph SLAM", T-RO 2014):
//
// 1. the exact marginal over the Markov blanket of the nodes to remove, linearized at the current
//    estimate, by the Schur complement of a sparse Cholesky factorization (ComputeMarginalTarget);
// 2. factors on a chosen topology whose information reproduces it (Nonlinear Factor Recovery): measurements
//    = the relative poses at the marginal's mean (by default the current estimate: zero residual at the
//    linearization point), information chosen to minimize the KL divergence to the target —
//    - kChowLiuTree: relative-pose factors on the spanning tree that minimizes that divergence, each with
//      the closed-form information (the inverse of its relative pose's covariance under the target);
//    - kDense: one n-ary factor over the whole blanket whose information is the target itself expressed
//      in relative poses from a root, and whose offset is the target's mean (exact: KLD 0 up to
//      rounding);
// 3. the graph rewritten: removed nodes and every factor touching them gone, the recovered factors added.
//
// Every marginalization reports its KLD against the exact linearized marginal.

#include <Eigen/Core>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "components/pose_graph/core/graph.h"

namespace ralc::pose_graph {

// The exact marginal, linearized at the current estimate, over the kept nodes adjacent to removed ones.
struct MarginalTarget {
  std::vector<NodeId> blanket;  // ascending
  std::vector<Pose2> estimate;  // linearization point, one per blanket node
  Eigen::MatrixXd information;  // 3|B| x 3|B| over (x, y, theta) of the blanket nodes, in that order
  // The linearized marginal's mean: the estimate moved by one Gauss-Newton step of the removed factors
  // (-Lambda^+ eta, eta the Schur-complemented gradient; the gauge held at the first node). Equal to the
  // estimate when the removed factors alone are at their optimum. The recovered measurements are taken
  // here.
  std::vector<Pose2> mean;
};

// Linearizes every factor touching a node of `remove` (relative, prior and dense factors) and eliminates
// those nodes by the Schur complement (sparse Cholesky of the removed block). Without absolute information
// (priors) the result keeps the gauge's rank deficiency (3). std::invalid_argument when `remove` names a
// missing or fixed node, or the removed block is singular (removed nodes that nothing constrains).
MarginalTarget ComputeMarginalTarget(const PoseGraph& graph, const std::set<NodeId>& remove);

// The spanning tree over the blanket whose relative-pose factors (with the closed-form information of
// RecoverTreeFactors) come closest to the target in KL divergence: the Chow-Liu tree in relative-pose
// coordinates. With the gauge fixed at a root, the poses map to the tree's relative poses by a unit
// triangular linear map, so D_KL(P || Q_tree) = 1/2 (sum over tree edges of ln det C_e - ln det Sigma),
// C_e the covariance of edge e's relative pose under P: the best tree is the minimum spanning tree under
// the weights ln det C_ij (Prim's algorithm over all pairs).
std::vector<std::pair<NodeId, NodeId>> ChowLiuTree(const MarginalTarget& target);

// Relative-pose factors between blanket nodes on the tree `edges` (pairs of blanket node ids): measurement
// = the relative pose at the target's mean, information = the inverse of that relative pose's covariance under the
// target (the KL-minimizing choice on a tree, Mazuran et al., Sec. 4). Factors have kind kMarginal. The
// tree keeps relative information only: absolute information in the target (from priors) is dropped.
std::vector<RelativeFactor> RecoverTreeFactors(const MarginalTarget& target,
                                               const std::vector<std::pair<NodeId, NodeId>>& edges);

// One n-ary factor over the blanket (root = its first node) carrying the target exactly: measurements at
// the linearization point, information and mean (as the offset) of the linearized marginal.
// std::invalid_argument when the blanket has fewer than two nodes.
DenseFactor RecoverDenseFactor(const MarginalTarget& target);

// The information over the blanket that a set of factors implies, linearized at the target's estimate.
Eigen::MatrixXd ImpliedInformation(const MarginalTarget& target, const std::vector<RelativeFactor>& factors,
                                   const std::vector<DenseFactor>& denses = {});

// D_KL(P || Q) for zero-mean Gaussians given by information matrices over the blanket, with the gauge fixed
// at the first blanket node (its rows and columns dropped); infinity when Q is singular there.
double GaussianKld(const Eigen::MatrixXd& p_information, const Eigen::MatrixXd& q_information);

enum class MarginalTopology { kChowLiuTree, kDense };
const char* ToString(MarginalTopology t);
// "tree" / "chow_liu" or "dense"; std::invalid_argument otherwise.
MarginalTopology ParseTopology(const std::string& name);

struct MarginalizationOptions {
  MarginalTopology topology = MarginalTopology::kChowLiuTree;
  // Where the constraint is centred (the marginal's mean is not the current estimate in general: the
  // rest of the graph pulls the blanket away from where the removed factors alone put it):
  //   kLinearizedMean (default): the linearized marginal's mean, one Gauss-Newton step of the removed
  //     factors from the estimate. The dense factor carries it as an offset in its errors' coordinates
  //     (exact to first order: M3500 re-optimizes to within 3 mm RMS of the full optimum even with 97% of
  //     its nodes marginalized cell by cell); tree factors take their measurements there (one to five
  //     10 m cells of M3500: 0.8 mm / 29 mm RMS, better than the current estimate; but with 97% removed,
  //     long steps of weakly constrained blankets make it 0.54 m, docs/benchmarks.md);
  //   kCurrentEstimate: the estimate itself (right when the removed factors are at their own optimum;
  //     on a noisy ring it leaves the reduced graph's optimum up to 2.6 cm off, tests);
  //   kLocalOptimum: optimize the subgraph of the factors touching the removed nodes first (blanket free,
  //     its gauge held) and linearize at its optimum (Mazuran et al., Sec. 3).
  enum class Mean { kLinearizedMean, kCurrentEstimate, kLocalOptimum };
  Mean mean = Mean::kLinearizedMean;
};

struct MarginalizationReport {
  std::size_t removed = 0;          // nodes
  std::size_t blanket = 0;          // kept nodes the removed ones touched
  std::size_t factors_removed = 0;  // factors that touched a removed node
  std::size_t factors_added = 0;
  double kld = 0;            // of the recovered factors against the exact linearized marginal
  int local_iterations = 0;  // of the local optimization (kLocalOptimum)
  double time_s = 0;
};

// The subgraph of the factors touching `remove`: those nodes, their blanket and those factors.
PoseGraph BlanketSubgraph(const PoseGraph& graph, const std::set<NodeId>& remove);

// Marginalizes `remove` out of the graph (steps 1-3 above). Removed nodes that fall into separate pieces
// (connected only through kept nodes, e.g. two passes through a region) are marginalized piece by piece,
// each with its own blanket; the report sums them (kld: the sum, which is the KLD of the product). A
// blanket of one node gets a prior when the target holds absolute information and nothing otherwise.
// Throws as ComputeMarginalTarget.
MarginalizationReport Marginalize(PoseGraph& graph, const std::set<NodeId>& remove,
                                  const MarginalizationOptions& options = {});

// Anchors of a region: the `count` nodes of `region` to keep when the rest is marginalized, chosen greedily
// for spatial spread and visual features: each pick maximizes D_i * (1 + f_i / f_max) / 2, D_i the distance
// to the nearest anchor already chosen (for the first pick, to the region's centroid) and f_i the node's
// feature count (`features`; missing nodes count 0; all zero: spread alone). Ties go to the lower id. All
// of the region's nodes when count >= its size; nodes not in the graph are ignored.
std::vector<NodeId> SelectAnchors(const PoseGraph& graph, const std::vector<NodeId>& region,
                                  const std::map<NodeId, std::size_t>& features, int count);

}  // namespace ralc::pose_graph
