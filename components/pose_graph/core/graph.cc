#include "components/pose_graph/core/graph.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <set>
#include <stdexcept>

namespace ralc::pose_graph {

bool IsSymmetricPositiveDefinite(const Eigen::Matrix3d& m) {
  if (!m.allFinite()) return false;
  if ((m - m.transpose()).cwiseAbs().maxCoeff() > 1e-9 * std::max(1.0, m.cwiseAbs().maxCoeff())) return false;
  Eigen::LLT<Eigen::Matrix3d> llt(m);
  return llt.info() == Eigen::Success;
}

void PoseGraph::AddNode(NodeId id, const Pose2& pose, bool fixed) { nodes_[id] = Node{id, pose, fixed}; }

void PoseGraph::RemoveNode(NodeId id) { RemoveNodes({id}); }

void PoseGraph::RemoveNodes(const std::set<NodeId>& ids) {
  auto gone = [&](NodeId id) { return ids.count(id) != 0; };
  for (const NodeId id : ids) nodes_.erase(id);
  relatives_.erase(std::remove_if(relatives_.begin(), relatives_.end(),
                                  [&](const RelativeFactor& f) { return gone(f.from) || gone(f.to); }),
                   relatives_.end());
  priors_.erase(std::remove_if(priors_.begin(), priors_.end(), [&](const PriorFactor& f) { return gone(f.node); }),
                priors_.end());
  denses_.erase(std::remove_if(denses_.begin(), denses_.end(),
                               [&](const DenseFactor& f) { return std::any_of(f.nodes.begin(), f.nodes.end(), gone); }),
                denses_.end());
}

Eigen::VectorXd DenseFactor::Error(const std::vector<Pose2>& poses) const {
  const int n = static_cast<int>(nodes.size());
  Eigen::VectorXd e(3 * n);
  e.segment<3>(0) = Between(measurements[0], poses[0]).ToVector();
  for (int k = 1; k < n; ++k) e.segment<3>(3 * k) = RelativeError(poses[0], poses[k], measurements[k]);
  if (offset.size() == e.size()) e -= offset;
  return e;
}

void PoseGraph::AddDense(DenseFactor f) {
  const std::size_t n = f.nodes.size();
  if (n < 2) throw std::invalid_argument("dense factor over fewer than two nodes");
  std::set<NodeId> seen;
  for (const NodeId id : f.nodes) {
    if (!HasNode(id)) throw std::invalid_argument("dense factor names missing node " + std::to_string(id));
    if (!seen.insert(id).second) throw std::invalid_argument("dense factor repeats node " + std::to_string(id));
  }
  if (f.measurements.size() != n || f.sqrt_information.cols() != static_cast<Eigen::Index>(3 * n) ||
      f.sqrt_information.rows() < 1 || f.sqrt_information.rows() > static_cast<Eigen::Index>(3 * n)) {
    throw std::invalid_argument("dense factor: sizes of nodes, measurements and sqrt_information disagree");
  }
  if (!f.sqrt_information.allFinite()) throw std::invalid_argument("dense factor: information is not finite");
  if (f.offset.size() != 0 && (f.offset.size() != static_cast<Eigen::Index>(3 * n) || !f.offset.allFinite())) {
    throw std::invalid_argument("dense factor: offset must be empty or 3 values per node, finite");
  }
  denses_.push_back(std::move(f));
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
  std::vector<Pose2> poses;
  for (const auto& d : denses_) {
    poses.clear();
    for (const NodeId id : d.nodes) poses.push_back(nodes_.at(id).pose);
    chi2 += (d.sqrt_information * d.Error(poses)).squaredNorm();
  }
  return chi2;
}

}  // namespace ralc::pose_graph
