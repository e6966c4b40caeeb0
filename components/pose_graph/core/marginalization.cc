#include "components/pose_graph/core/marginalization.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <limits>
#include <map>
#include <stdexcept>

#include "components/pose_graph/core/relative_pose_cost.h"

namespace ralc::pose_graph {

namespace {

// Whitened Jacobians (d r / d pose_i, d r / d pose_j) of a relative factor at the given poses.
std::pair<Eigen::Matrix3d, Eigen::Matrix3d> Jacobians(const Pose2& pi, const Pose2& pj, const Pose2& z,
                                                      const Eigen::Matrix3d& information) {
  RelativePoseCost cost(z, information);
  const double a[3] = {pi.x, pi.y, pi.theta}, b[3] = {pj.x, pj.y, pj.theta};
  const double* params[2] = {a, b};
  double r[3];
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> ji, jj;
  double* jac[2] = {ji.data(), jj.data()};
  cost.Evaluate(params, r, jac);
  return {ji, jj};
}

int IndexOf(const std::vector<NodeId>& ids, NodeId id) {
  const auto it = std::lower_bound(ids.begin(), ids.end(), id);
  return it != ids.end() && *it == id ? static_cast<int>(it - ids.begin()) : -1;
}

}  // namespace

MarginalTarget ComputeMarginalTarget(const PoseGraph& graph, const std::set<NodeId>& remove) {
  for (const NodeId id : remove) {
    if (!graph.HasNode(id)) throw std::invalid_argument("cannot marginalize missing node " + std::to_string(id));
  }
  std::set<NodeId> blanket;
  for (const auto& f : graph.relatives()) {
    const bool a = remove.count(f.from) != 0, b = remove.count(f.to) != 0;
    if (a && !b) blanket.insert(f.to);
    if (b && !a) blanket.insert(f.from);
  }
  // Order: removed nodes first, then the blanket.
  std::map<NodeId, int> index;
  for (const NodeId id : remove) index.emplace(id, static_cast<int>(index.size()));
  for (const NodeId id : blanket) index.emplace(id, static_cast<int>(index.size()));
  const int nr = static_cast<int>(remove.size()), nb = static_cast<int>(blanket.size());
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(3 * (nr + nb), 3 * (nr + nb));
  for (const auto& f : graph.relatives()) {
    if (remove.count(f.from) == 0 && remove.count(f.to) == 0) continue;
    const auto [ji, jj] = Jacobians(graph.node(f.from).pose, graph.node(f.to).pose, f.measurement, f.information);
    const int i = index.at(f.from), j = index.at(f.to);
    H.block<3, 3>(3 * i, 3 * i) += ji.transpose() * ji;
    H.block<3, 3>(3 * j, 3 * j) += jj.transpose() * jj;
    H.block<3, 3>(3 * i, 3 * j) += ji.transpose() * jj;
    H.block<3, 3>(3 * j, 3 * i) += jj.transpose() * ji;
  }
  for (const auto& p : graph.priors()) {
    if (remove.count(p.node) == 0) continue;
    // A prior is a relative factor from its (constant) measurement with the identity as measurement.
    const auto [jz, jp] = Jacobians(p.measurement, graph.node(p.node).pose, Pose2{}, p.information);
    (void)jz;
    const int i = index.at(p.node);
    H.block<3, 3>(3 * i, 3 * i) += jp.transpose() * jp;
  }
  MarginalTarget t;
  t.blanket.assign(blanket.begin(), blanket.end());
  for (const NodeId id : t.blanket) t.estimate.push_back(graph.node(id).pose);
  const Eigen::MatrixXd Hrr = H.topLeftCorner(3 * nr, 3 * nr);
  const Eigen::MatrixXd Hrb = H.topRightCorner(3 * nr, 3 * nb);
  const Eigen::MatrixXd Hbb = H.bottomRightCorner(3 * nb, 3 * nb);
  Eigen::LDLT<Eigen::MatrixXd> ldlt(Hrr);
  if (ldlt.info() != Eigen::Success || ldlt.rcond() < 1e-14) {
    throw std::invalid_argument("the removed nodes are not constrained by anything kept (singular block)");
  }
  t.information = Hbb - Hrb.transpose() * ldlt.solve(Hrb);
  t.information = 0.5 * (t.information + t.information.transpose());
  return t;
}

Eigen::MatrixXd ImpliedInformation(const MarginalTarget& target, const std::vector<RelativeFactor>& factors) {
  const int nb = static_cast<int>(target.blanket.size());
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(3 * nb, 3 * nb);
  for (const auto& f : factors) {
    const int i = IndexOf(target.blanket, f.from), j = IndexOf(target.blanket, f.to);
    if (i < 0 || j < 0) throw std::invalid_argument("factor endpoint outside the blanket");
    const auto [ji, jj] = Jacobians(target.estimate[i], target.estimate[j], f.measurement, f.information);
    Q.block<3, 3>(3 * i, 3 * i) += ji.transpose() * ji;
    Q.block<3, 3>(3 * j, 3 * j) += jj.transpose() * jj;
    Q.block<3, 3>(3 * i, 3 * j) += ji.transpose() * jj;
    Q.block<3, 3>(3 * j, 3 * i) += jj.transpose() * ji;
  }
  return Q;
}

std::vector<RelativeFactor> RecoverTreeFactors(const MarginalTarget& target,
                                               const std::vector<std::pair<NodeId, NodeId>>& edges) {
  const int nb = static_cast<int>(target.blanket.size());
  if (nb < 2) return {};
  // Covariance with the gauge fixed at the first blanket node; relative poses do not depend on the gauge.
  const int d = 3 * (nb - 1);
  const Eigen::MatrixXd reduced = target.information.bottomRightCorner(d, d);
  Eigen::LDLT<Eigen::MatrixXd> ldlt(reduced);
  if (ldlt.info() != Eigen::Success) throw std::invalid_argument("target information is singular beyond the gauge");
  Eigen::MatrixXd sigma = Eigen::MatrixXd::Zero(3 * nb, 3 * nb);
  sigma.bottomRightCorner(d, d) = ldlt.solve(Eigen::MatrixXd::Identity(d, d));
  std::vector<RelativeFactor> out;
  for (const auto& [a, b] : edges) {
    const int i = IndexOf(target.blanket, a), j = IndexOf(target.blanket, b);
    if (i < 0 || j < 0 || i == j) throw std::invalid_argument("tree edge outside the blanket");
    RelativeFactor f;
    f.from = a;
    f.to = b;
    f.kind = FactorKind::kMarginal;
    f.measurement = Between(target.estimate[i], target.estimate[j]);
    // Unwhitened Jacobian of the relative pose (identity information) w.r.t. both endpoints.
    const auto [ji, jj] = Jacobians(target.estimate[i], target.estimate[j], f.measurement, Eigen::Matrix3d::Identity());
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3, 3 * nb);
    J.block<3, 3>(0, 3 * i) = ji;
    J.block<3, 3>(0, 3 * j) = jj;
    const Eigen::Matrix3d cov = J * sigma * J.transpose();
    Eigen::Matrix3d info = cov.inverse();
    info = 0.5 * (info + info.transpose());
    f.information = info;
    out.push_back(f);
  }
  return out;
}

double GaussianKld(const Eigen::MatrixXd& p_information, const Eigen::MatrixXd& q_information) {
  const int d = static_cast<int>(p_information.rows()) - 3;
  if (d <= 0) return 0.0;
  const Eigen::MatrixXd P = p_information.bottomRightCorner(d, d);
  const Eigen::MatrixXd Q = q_information.bottomRightCorner(d, d);
  Eigen::LDLT<Eigen::MatrixXd> p_ldlt(P), q_ldlt(Q);
  if (q_ldlt.info() != Eigen::Success || (q_ldlt.vectorD().array() <= 0).any()) {
    return std::numeric_limits<double>::infinity();
  }
  // D(P||Q) = 1/2 [tr(Q P^-1) - d - ln det(Q P^-1)] with P, Q information matrices.
  const Eigen::MatrixXd QPinv = Q * p_ldlt.solve(Eigen::MatrixXd::Identity(d, d));
  const double logdet = q_ldlt.vectorD().array().log().sum() - p_ldlt.vectorD().array().log().sum();
  return 0.5 * (QPinv.trace() - d - logdet);
}

}  // namespace ralc::pose_graph
