#pragma once

// A 2D pose graph: nodes (id, pose, fixed) and factors (relative poses with information, priors, and the
// factors marginalization recovers). chi2 = sum e^T Omega e over all factors, without robust kernel and
// without 1/2.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "components/pose_graph/core/se2.h"

namespace ralc::pose_graph {

using NodeId = std::uint64_t;

enum class FactorKind { kOdometry, kLoopClosure, kMarginal, kPrior };
enum class RobustKernel { kNone, kHuber, kCauchy };

struct Node {
  NodeId id = 0;
  Pose2 pose;  // T_map_node
  bool fixed = false;
};

// A measurement of node `to` in the frame of node `from`.
struct RelativeFactor {
  NodeId from = 0;
  NodeId to = 0;
  Pose2 measurement;
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();  // over (x, y, theta)
  FactorKind kind = FactorKind::kOdometry;
  RobustKernel kernel = RobustKernel::kNone;
  double kernel_width = 1.0;  // in units of the whitened residual norm
};

// An n-ary factor over nodes[0..n-1] (nodes[0] the root), from a dense marginalization: the errors
//   e_0 = (Z_0^-1 T_0)                      the root's pose against measurements[0]
//   e_k = RelativeError(T_0, T_k, Z_k)      node k in the root's frame against measurements[k], k >= 1
// stacked into e (3n), whitened as r = sqrt_information * (e - offset) (m x 3n, m <= 3n;
// sqrt_information^T sqrt_information is the information over e; offset: where in e the constraint's
// mean lies, empty for zero — a generic linear constraint in the errors' coordinates, Carlevaris-Bianco
// et al. 2014). Without absolute information the rows for e_0 are absent in effect (their columns are
// zero) and the factor only constrains relative poses.
struct DenseFactor {
  std::vector<NodeId> nodes;
  std::vector<Pose2> measurements;
  Eigen::MatrixXd sqrt_information;
  Eigen::VectorXd offset;  // 3n, or empty
  FactorKind kind = FactorKind::kMarginal;

  // The stacked error e (3n) at the given node poses (in the order of `nodes`), less the offset.
  Eigen::VectorXd Error(const std::vector<Pose2>& poses) const;
};

// A measurement of a node's absolute pose.
struct PriorFactor {
  NodeId node = 0;
  Pose2 measurement;
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
};

class PoseGraph {
 public:
  // Adds or replaces a node.
  void AddNode(NodeId id, const Pose2& pose, bool fixed = false);
  bool HasNode(NodeId id) const { return nodes_.count(id) != 0; }
  Node& node(NodeId id) { return nodes_.at(id); }
  const Node& node(NodeId id) const { return nodes_.at(id); }
  void RemoveNode(NodeId id);                     // and every factor touching it
  void RemoveNodes(const std::set<NodeId>& ids);  // the same for many nodes, in one pass over the factors

  // std::invalid_argument when an endpoint does not exist or the information is not symmetric positive
  // definite.
  void AddRelative(const RelativeFactor& f);
  void AddPrior(const PriorFactor& f);
  // std::invalid_argument when a node is missing or repeated, sizes disagree or a value is not finite.
  void AddDense(DenseFactor f);

  const std::map<NodeId, Node>& nodes() const { return nodes_; }
  std::map<NodeId, Node>& mutable_nodes() { return nodes_; }  // poses and fixed flags; ids are keys
  const std::vector<RelativeFactor>& relatives() const { return relatives_; }
  const std::vector<PriorFactor>& priors() const { return priors_; }
  const std::vector<DenseFactor>& denses() const { return denses_; }
  std::vector<RelativeFactor>& mutable_relatives() { return relatives_; }

  std::size_t num_nodes() const { return nodes_.size(); }
  std::size_t num_factors() const { return relatives_.size() + priors_.size() + denses_.size(); }

  double Chi2() const;

 private:
  std::map<NodeId, Node> nodes_;
  std::vector<RelativeFactor> relatives_;
  std::vector<PriorFactor> priors_;
  std::vector<DenseFactor> denses_;
};

// True when m is symmetric (to 1e-9 relative) and positive definite.
bool IsSymmetricPositiveDefinite(const Eigen::Matrix3d& m);

}  // namespace ralc::pose_graph
