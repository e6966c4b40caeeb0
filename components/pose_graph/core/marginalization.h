#pragma once

// Building blocks of keyframe marginalization (Mazuran et al., "Nonlinear factor recovery for long-term
// SLAM", IJRR 2016; Carlevaris-Bianco et al., "Generic node removal for factor-graph SLAM", T-RO 2014):
// the exact linearized marginal over the Markov blanket of the nodes to remove (Schur complement), the
// closed-form recovery of relative-pose factors on a given tree topology, and the KL divergence of an
// approximation against the exact marginal. Choosing the topology (Chow-Liu tree, dense) and rewriting
// the graph are the next step (#4).

#include <Eigen/Core>
#include <set>
#include <utility>
#include <vector>

#include "components/pose_graph/core/graph.h"

namespace ralc::pose_graph {

// The exact marginal, linearized at the current estimate, over the kept nodes adjacent to removed ones.
struct MarginalTarget {
  std::vector<NodeId> blanket;  // ascending
  std::vector<Pose2> estimate;  // linearization point, one per blanket node
  Eigen::MatrixXd information;  // 3|B| x 3|B| over (x, y, theta) of the blanket nodes, in that order
};

// Linearizes every factor touching a node of `remove` (relative factors and priors) and eliminates those
// nodes by the Schur complement. Without priors the result keeps the gauge's rank deficiency (3).
// std::invalid_argument when `remove` names a missing node or the removed block is singular (a removed
// set that nothing outside constrains).
MarginalTarget ComputeMarginalTarget(const PoseGraph& graph, const std::set<NodeId>& remove);

// Relative-pose factors between blanket nodes on the tree `edges` (pairs of blanket node ids): measurement
// = the current relative estimate (zero residual at the linearization point), information = the inverse of
// that relative pose's covariance under the target. For a tree this minimizes the KL divergence in closed
// form (Mazuran et al., Sec. 4). Factors have kind kMarginal.
std::vector<RelativeFactor> RecoverTreeFactors(const MarginalTarget& target,
                                               const std::vector<std::pair<NodeId, NodeId>>& edges);

// The information over the blanket that a set of relative factors implies, linearized at the target's
// estimate.
Eigen::MatrixXd ImpliedInformation(const MarginalTarget& target, const std::vector<RelativeFactor>& factors);

// D_KL(P || Q) for zero-mean Gaussians given by information matrices over the blanket, with the gauge fixed
// at the first blanket node (its rows and columns dropped); infinity when Q is singular there.
double GaussianKld(const Eigen::MatrixXd& p_information, const Eigen::MatrixXd& q_information);

}  // namespace ralc::pose_graph
