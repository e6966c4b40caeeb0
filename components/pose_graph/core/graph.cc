#include "components/pose_graph/core/graph.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <stdexcept>

namespace ralc::pose_graph {

bool IsSymmetricPositiveDefinite(const Eigen::Matrix3d& m) {
  if (!m.allFinite()) return false;
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-9 * std::max(1.0, m.cwiseAbs().maxCoeff())) return false;
  Eigen::LLT<Eigen::Matrix3d> llt(m);
  return llt.info() == Eigen::Success;
}

void PoseGraph::AddNode(NodeId id, const Pose2& pose, bool fixed) { nodes_[id] = Node{id, pose, fixed}; }

void PoseGraph::RemoveNode(NodeId id) {
  nodes_.erase(id);
  relatives_.erase(std::remove_if(relatives_.begin(), relatives_.end(),
                                  [&](const RelativeFactor& f) { return f.from == id || f.to == id; }),
                   relatives_.end());
  priors_.erase(std::remove_if(priors_.begin(), priors_.end(), [&](const PriorFactor& f) { return f.node == id; }),
                priors_.end());
}

void PoseGraph::AddRelative(const RelativeFactor& f) {
  if (!HasNode(f.from) || !HasNode(f.to)) {
    throw std::invalid_argument("factor " + std::to_string(f.from) + " -> " + std::to_string(f.to) +
                                " names a node that does not exist");
  }
  if (f.from == f.to) throw std::invalid_argument("factor from a node to itself: " + std::to_string(f.from));
  if (!IsSymmetricPositiveDefinite(f.information)) {
    throw std::invalid_argument("factor " + std::to_string(f.from) + " -> " + std::to_string(f.to) +
                                ": information is not symmetric positive definite");
  }
  relatives_.push_back(f);
}

void PoseGraph::AddPrior(const PriorFactor& f) {
  if (!HasNode(f.node)) throw std::invalid_argument("prior on missing node " + std::to_string(f.node));
  if (!IsSymmetricPositiveDefinite(f.information)) {
    throw std::invalid_argument("prior on " + std::to_string(f.node) + ": information is not positive definite");
  }
  priors_.push_back(f);
}

double PoseGraph::Chi2() const {
  double chi2 = 0;
  for (const auto& f : relatives_) {
    const Eigen::Vector3d e = RelativeError(nodes_.at(f.from).pose, nodes_.at(f.to).pose, f.measurement);
    chi2 += e.dot(f.information * e);
  }
  for (const auto& p : priors_) {
    const Eigen::Vector3d e = Between(p.measurement, nodes_.at(p.node).pose).ToVector();
    chi2 += e.dot(p.information * e);
  }
  return chi2;
}

}  // namespace ralc::pose_graph
