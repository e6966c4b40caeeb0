#pragma once

// A 2D pose graph: nodes (id, pose, fixed) and factors (relative poses with information, priors, and the
// factors marginalization recovers). chi2 = sum e^T Omega e over all factors, without robust kernel and
// without 1/2.

#include <Eigen/Core>
#include <cstdint>
#include <map>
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
  void RemoveNode(NodeId id);  // and every factor touching it

  // std::invalid_argument when an endpoint does not exist or the information is not symmetric positive
  // definite.
  void AddRelative(const RelativeFactor& f);
  void AddPrior(const PriorFactor& f);

  const std::map<NodeId, Node>& nodes() const { return nodes_; }
  const std::vector<RelativeFactor>& relatives() const { return relatives_; }
  const std::vector<PriorFactor>& priors() const { return priors_; }
  std::vector<RelativeFactor>& mutable_relatives() { return relatives_; }

  std::size_t num_nodes() const { return nodes_.size(); }
  std::size_t num_factors() const { return relatives_.size() + priors_.size(); }

  double Chi2() const;

 private:
  std::map<NodeId, Node> nodes_;
  std::vector<RelativeFactor> relatives_;
  std::vector<PriorFactor> priors_;
};

// True when m is symmetric (to 1e-9 relative) and positive definite.
bool IsSymmetricPositiveDefinite(const Eigen::Matrix3d& m);

}  // namespace ralc::pose_graph
