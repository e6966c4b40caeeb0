#include "components/pose_graph/core/marginalization.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "components/pose_graph/core/initialization.h"
#include "components/pose_graph/core/optimizer.h"
#include "components/pose_graph/core/relative_pose_cost.h"
#include "components/pose_graph/core/sparse_cholesky.h"

namespace ralc::pose_graph {

namespace {

// A factor linearized at the current estimate: whitened Jacobian blocks (m x 3), one per node.
struct LinearFactor {
  std::vector<std::pair<NodeId, Eigen::MatrixXd>> blocks;
  Eigen::VectorXd r;  // the whitened residual
};

Eigen::Matrix3d SqrtInfoT(const Eigen::Matrix3d& information) {
  return Eigen::LLT<Eigen::Matrix3d>(information).matrixL().transpose();
}

LinearFactor Linearize(const RelativeFactor& f, const Pose2& pi, const Pose2& pj) {
  const RelativeLinearization l = LinearizeRelative(pi, pj, f.measurement);
  const Eigen::Matrix3d s = SqrtInfoT(f.information);
  return LinearFactor{{{f.from, s * l.Ji}, {f.to, s * l.Jj}}, s * l.e};
}

LinearFactor Linearize(const PriorFactor& p, const Pose2& pose) {
  // A prior is the relative error from its constant measurement with the identity as measurement.
  const RelativeLinearization l = LinearizeRelative(p.measurement, pose, Pose2{});
  const Eigen::Matrix3d s = SqrtInfoT(p.information);
  return LinearFactor{{{p.node, s * l.Jj}}, s * l.e};
}

// The unwhitened Jacobian d e / d x (3n x 3n) of a dense factor's stacked error at `poses`.
Eigen::MatrixXd DenseErrorJacobian(const DenseFactor& d, const std::vector<Pose2>& poses) {
  const int n = static_cast<int>(d.nodes.size());
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  J.block<3, 3>(0, 0) = LinearizeRelative(d.measurements[0], poses[0], Pose2{}).Jj;
  for (int k = 1; k < n; ++k) {
    const RelativeLinearization l = LinearizeRelative(poses[0], poses[k], d.measurements[k]);
    J.block<3, 3>(3 * k, 0) = l.Ji;
    J.block<3, 3>(3 * k, 3 * k) = l.Jj;
  }
  return J;
}

LinearFactor Linearize(const DenseFactor& d, const std::vector<Pose2>& poses) {
  const Eigen::MatrixXd J = d.sqrt_information * DenseErrorJacobian(d, poses);
  LinearFactor lf;
  for (std::size_t k = 0; k < d.nodes.size(); ++k) lf.blocks.emplace_back(d.nodes[k], J.middleCols<3>(3 * k));
  lf.r = d.sqrt_information * d.Error(poses);
  return lf;
}

// Calls fn(LinearFactor) for every factor with a node in `touching` (all factors when null).
template <class Fn>
void ForEachLinearized(const PoseGraph& graph, const std::set<NodeId>* touching, Fn fn) {
  auto in = [&](NodeId id) { return touching == nullptr || touching->count(id) != 0; };
  for (const auto& f : graph.relatives()) {
    if (in(f.from) || in(f.to)) fn(Linearize(f, graph.node(f.from).pose, graph.node(f.to).pose));
  }
  for (const auto& p : graph.priors()) {
    if (in(p.node)) fn(Linearize(p, graph.node(p.node).pose));
  }
  std::vector<Pose2> poses;
  for (const auto& d : graph.denses()) {
    if (std::none_of(d.nodes.begin(), d.nodes.end(), in)) continue;
    poses.clear();
    for (const NodeId id : d.nodes) poses.push_back(graph.node(id).pose);
    fn(Linearize(d, poses));
  }
}

int IndexOf(const std::vector<NodeId>& ids, NodeId id) {
  const auto it = std::lower_bound(ids.begin(), ids.end(), id);
  return it != ids.end() && *it == id ? static_cast<int>(it - ids.begin()) : -1;
}

// The covariance over the blanket with the gauge fixed at the first node (its block zero).
Eigen::MatrixXd GaugeFixedCovariance(const MarginalTarget& target) {
  const int nb = static_cast<int>(target.blanket.size());
  const int d = 3 * (nb - 1);
  Eigen::MatrixXd sigma = Eigen::MatrixXd::Zero(3 * nb, 3 * nb);
  if (d <= 0) return sigma;
  Eigen::LDLT<Eigen::MatrixXd> ldlt(target.information.bottomRightCorner(d, d));
  if (ldlt.info() != Eigen::Success || (ldlt.vectorD().array() <= 0).any()) {
    throw std::invalid_argument("marginal target is singular beyond the gauge");
  }
  sigma.bottomRightCorner(d, d) = ldlt.solve(Eigen::MatrixXd::Identity(d, d));
  return sigma;
}

// Covariance of the relative pose i -> j (blanket indices) under sigma, in the error's frame.
Eigen::Matrix3d RelativeCovariance(const MarginalTarget& t, const Eigen::MatrixXd& sigma, int i, int j) {
  const RelativeLinearization l =
      LinearizeRelative(t.estimate[i], t.estimate[j], Between(t.estimate[i], t.estimate[j]));
  const Eigen::Matrix3d c = l.Ji * sigma.block<3, 3>(3 * i, 3 * i) * l.Ji.transpose() +
                            l.Jj * sigma.block<3, 3>(3 * j, 3 * j) * l.Jj.transpose() +
                            l.Ji * sigma.block<3, 3>(3 * i, 3 * j) * l.Jj.transpose() +
                            l.Jj * sigma.block<3, 3>(3 * j, 3 * i) * l.Ji.transpose();
  return 0.5 * (c + c.transpose());
}

}  // namespace

MarginalTarget ComputeMarginalTarget(const PoseGraph& graph, const std::set<NodeId>& remove) {
  for (const NodeId id : remove) {
    if (!graph.HasNode(id)) throw std::invalid_argument("cannot marginalize missing node " + std::to_string(id));
    if (graph.node(id).fixed) throw std::invalid_argument("cannot marginalize fixed node " + std::to_string(id));
  }
  std::set<NodeId> blanket;
  auto note = [&](const std::vector<NodeId>& ids) {
    if (std::none_of(ids.begin(), ids.end(), [&](NodeId id) { return remove.count(id) != 0; })) return;
    for (const NodeId id : ids) {
      if (remove.count(id) == 0) blanket.insert(id);
    }
  };
  for (const auto& f : graph.relatives()) note({f.from, f.to});
  for (const auto& d : graph.denses()) note(d.nodes);

  // Removed nodes indexed 0..nr-1, blanket nodes 0..nb-1 (separately).
  std::unordered_map<NodeId, int> ri, bi;
  for (const NodeId id : remove) ri.emplace(id, static_cast<int>(ri.size()));
  for (const NodeId id : blanket) bi.emplace(id, static_cast<int>(bi.size()));
  const int nr = static_cast<int>(remove.size()), nb = static_cast<int>(blanket.size());
  std::vector<Eigen::Triplet<double>> hrr;  // upper triangle
  Eigen::MatrixXd hrb = Eigen::MatrixXd::Zero(3 * nr, 3 * nb);
  Eigen::MatrixXd hbb = Eigen::MatrixXd::Zero(3 * nb, 3 * nb);
  Eigen::VectorXd gr = Eigen::VectorXd::Zero(3 * nr), gb = Eigen::VectorXd::Zero(3 * nb);  // J^T r
  ForEachLinearized(graph, &remove, [&](const LinearFactor& lf) {
    for (const auto& [a, ja] : lf.blocks) {
      const auto ra = ri.find(a);
      if (ra != ri.end()) {
        gr.segment<3>(3 * ra->second) += ja.transpose() * lf.r;
      } else {
        gb.segment<3>(3 * bi.at(a)) += ja.transpose() * lf.r;
      }
    }
    for (const auto& [a, ja] : lf.blocks) {
      for (const auto& [b, jb] : lf.blocks) {
        const Eigen::Matrix3d h = ja.transpose() * jb;
        const auto ra = ri.find(a), rb = ri.find(b);
        if (ra != ri.end() && rb != ri.end()) {
          if (ra->second > rb->second) continue;
          for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 3; ++c) {
              if (ra->second < rb->second || r <= c) hrr.emplace_back(3 * ra->second + r, 3 * rb->second + c, h(r, c));
            }
          }
        } else if (ra != ri.end()) {
          hrb.block<3, 3>(3 * ra->second, 3 * bi.at(b)) += h;
        } else if (rb == ri.end()) {
          hbb.block<3, 3>(3 * bi.at(a), 3 * bi.at(b)) += h;
        }
      }
    }
  });
  MarginalTarget t;
  t.blanket.assign(blanket.begin(), blanket.end());
  for (const NodeId id : t.blanket) t.estimate.push_back(graph.node(id).pose);
  t.mean = t.estimate;
  if (nr == 0) {
    t.information = Eigen::MatrixXd::Zero(3 * nb, 3 * nb);
    return t;
  }
  SparseCholesky chol;
  if (!chol.Factorize(3 * nr, hrr)) {
    throw std::invalid_argument("the removed nodes are not constrained by anything kept (singular block)");
  }
  if (nb == 0) {
    t.information = hbb;
    return t;
  }
  const Eigen::MatrixXd x = chol.Solve(hrb);  // Hrr^-1 Hrb
  t.information = hbb - hrb.transpose() * x;
  t.information = 0.5 * (t.information + t.information.transpose());
  // The mean: Lambda delta = -eta, eta = g_b - Hbr Hrr^-1 g_r, with the first blanket node held.
  const Eigen::VectorXd eta = gb - x.transpose() * gr;
  const int d = 3 * (nb - 1);
  if (d > 0) {
    Eigen::LDLT<Eigen::MatrixXd> ldlt(t.information.bottomRightCorner(d, d));
    if (ldlt.info() == Eigen::Success && (ldlt.vectorD().array() > 0).all()) {
      const Eigen::VectorXd delta = -ldlt.solve(eta.tail(d));
      for (int k = 1; k < nb; ++k) {
        const Pose2& e = t.estimate[k];
        t.mean[k] = Pose2{e.x + delta(3 * k - 3), e.y + delta(3 * k - 2), WrapAngle(e.theta + delta(3 * k - 1))};
      }
    }
  }
  return t;
}

std::vector<std::pair<NodeId, NodeId>> ChowLiuTree(const MarginalTarget& target) {
  const int nb = static_cast<int>(target.blanket.size());
  std::vector<std::pair<NodeId, NodeId>> edges;
  if (nb < 2) return edges;
  const Eigen::MatrixXd sigma = GaugeFixedCovariance(target);
  auto weight = [&](int i, int j) {
    const double det = RelativeCovariance(target, sigma, i, j).determinant();
    return det > 0 ? std::log(det) : std::numeric_limits<double>::infinity();
  };
  // Prim's algorithm on the complete graph, O(nb^2) weights.
  std::vector<bool> in_tree(nb, false);
  std::vector<double> best(nb, std::numeric_limits<double>::infinity());
  std::vector<int> parent(nb, -1);
  in_tree[0] = true;
  for (int j = 1; j < nb; ++j) best[j] = weight(0, j), parent[j] = 0;
  for (int step = 1; step < nb; ++step) {
    int next = -1;
    for (int j = 0; j < nb; ++j) {
      if (!in_tree[j] && (next < 0 || best[j] < best[next])) next = j;
    }
    in_tree[next] = true;
    edges.emplace_back(target.blanket[parent[next]], target.blanket[next]);
    for (int j = 0; j < nb; ++j) {
      if (in_tree[j]) continue;
      const double w = weight(next, j);
      if (w < best[j]) best[j] = w, parent[j] = next;
    }
  }
  return edges;
}

std::vector<RelativeFactor> RecoverTreeFactors(const MarginalTarget& target,
                                               const std::vector<std::pair<NodeId, NodeId>>& edges) {
  if (target.blanket.size() < 2) return {};
  const Eigen::MatrixXd sigma = GaugeFixedCovariance(target);
  std::vector<RelativeFactor> out;
  for (const auto& [a, b] : edges) {
    const int i = IndexOf(target.blanket, a), j = IndexOf(target.blanket, b);
    if (i < 0 || j < 0 || i == j) throw std::invalid_argument("tree edge outside the blanket");
    RelativeFactor f;
    f.from = a;
    f.to = b;
    f.kind = FactorKind::kMarginal;
    f.measurement = Between(target.mean[i], target.mean[j]);
    Eigen::Matrix3d info = RelativeCovariance(target, sigma, i, j).inverse();
    f.information = 0.5 * (info + info.transpose());
    out.push_back(f);
  }
  return out;
}

DenseFactor RecoverDenseFactor(const MarginalTarget& target) {
  const int n = static_cast<int>(target.blanket.size());
  if (n < 2) throw std::invalid_argument("a dense factor needs a blanket of at least two nodes");
  // Measurements at the linearization point, the mean as an offset in the errors' coordinates: the
  // factor's quadratic model there is the linearized marginal exactly (information and mean), with the
  // gauge directions mapping onto e_0 and carrying no information.
  DenseFactor d;
  d.nodes = target.blanket;
  d.measurements.push_back(target.estimate[0]);
  for (int k = 1; k < n; ++k) d.measurements.push_back(Between(target.estimate[0], target.estimate[k]));
  // The target in the factor's error coordinates: Lambda_e = J^-T Lambda J^-1 (J invertible: block
  // triangular with rotations on the diagonal).
  const Eigen::MatrixXd J = DenseErrorJacobian(d, target.estimate);
  const Eigen::PartialPivLU<Eigen::MatrixXd> lu(J);
  const Eigen::MatrixXd jinv = lu.inverse();
  Eigen::MatrixXd info_e = jinv.transpose() * target.information * jinv;
  info_e = 0.5 * (info_e + info_e.transpose());
  // Whitening by the eigen-decomposition, dropping the null directions (the gauge, without priors).
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(info_e);
  const Eigen::VectorXd& lambda = eig.eigenvalues();
  const double floor = 1e-10 * std::max(lambda.maxCoeff(), 0.0);
  int rank = 0;
  for (int k = 0; k < lambda.size(); ++k) rank += lambda(k) > floor ? 1 : 0;
  if (rank == 0) throw std::invalid_argument("marginal target carries no information");
  d.sqrt_information.resize(rank, 3 * n);
  int row = 0;
  for (int k = 0; k < lambda.size(); ++k) {
    if (lambda(k) <= floor) continue;
    d.sqrt_information.row(row++) = std::sqrt(lambda(k)) * eig.eigenvectors().col(k).transpose();
  }
  // offset = J (mean - estimate): where the linearized marginal is centred, in the errors' coordinates.
  Eigen::VectorXd delta(3 * n);
  for (int k = 0; k < n; ++k) {
    const Pose2& m = target.mean[k];
    const Pose2& e = target.estimate[k];
    delta.segment<3>(3 * k) << m.x - e.x, m.y - e.y, WrapAngle(m.theta - e.theta);
  }
  if (delta.cwiseAbs().maxCoeff() > 0) d.offset = J * delta;
  return d;
}

Eigen::MatrixXd ImpliedInformation(const MarginalTarget& target, const std::vector<RelativeFactor>& factors,
                                   const std::vector<DenseFactor>& denses) {
  const int nb = static_cast<int>(target.blanket.size());
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(3 * nb, 3 * nb);
  auto add = [&](const LinearFactor& lf) {
    for (const auto& [a, ja] : lf.blocks) {
      for (const auto& [b, jb] : lf.blocks) {
        const int i = IndexOf(target.blanket, a), j = IndexOf(target.blanket, b);
        if (i < 0 || j < 0) throw std::invalid_argument("factor endpoint outside the blanket");
        Q.block<3, 3>(3 * i, 3 * j) += ja.transpose() * jb;
      }
    }
  };
  auto pose = [&](NodeId id) {
    const int i = IndexOf(target.blanket, id);
    if (i < 0) throw std::invalid_argument("factor endpoint outside the blanket");
    return target.estimate[i];
  };
  for (const auto& f : factors) add(Linearize(f, pose(f.from), pose(f.to)));
  for (const auto& d : denses) {
    std::vector<Pose2> poses;
    for (const NodeId id : d.nodes) poses.push_back(pose(id));
    add(Linearize(d, poses));
  }
  return Q;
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
  return std::max(0.0, 0.5 * (QPinv.trace() - d - logdet));
}

const char* ToString(MarginalTopology t) { return t == MarginalTopology::kDense ? "dense" : "tree"; }

MarginalTopology ParseTopology(const std::string& name) {
  if (name == "tree" || name == "chow_liu") return MarginalTopology::kChowLiuTree;
  if (name == "dense") return MarginalTopology::kDense;
  throw std::invalid_argument("unknown marginalization topology '" + name + "' (tree, dense)");
}

PoseGraph BlanketSubgraph(const PoseGraph& graph, const std::set<NodeId>& remove) {
  PoseGraph sub;
  auto take = [&](NodeId id) {
    if (!sub.HasNode(id)) sub.AddNode(id, graph.node(id).pose, graph.node(id).fixed);
  };
  auto touches = [&](const std::vector<NodeId>& ids) {
    return std::any_of(ids.begin(), ids.end(), [&](NodeId id) { return remove.count(id) != 0; });
  };
  for (const NodeId id : remove) take(id);
  for (const auto& f : graph.relatives()) {
    if (!touches({f.from, f.to})) continue;
    take(f.from);
    take(f.to);
    sub.AddRelative(f);
  }
  for (const auto& p : graph.priors()) {
    if (remove.count(p.node) != 0) sub.AddPrior(p);
  }
  for (const auto& d : graph.denses()) {
    if (!touches(d.nodes)) continue;
    for (const NodeId id : d.nodes) take(id);
    sub.AddDense(d);
  }
  return sub;
}

MarginalizationReport Marginalize(PoseGraph& graph, const std::set<NodeId>& remove,
                                  const MarginalizationOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  MarginalizationReport report;
  for (const NodeId id : remove) {
    if (!graph.HasNode(id)) throw std::invalid_argument("cannot marginalize missing node " + std::to_string(id));
  }
  PoseGraph sub = BlanketSubgraph(graph, remove);
  // Removed nodes in separate pieces (a region the robot crossed twice) have separate blankets, each with
  // its own gauge: one marginalization per piece.
  const auto pieces = ConnectedComponents(sub);
  if (pieces.size() > 1) {
    for (const auto& piece : pieces) {
      std::set<NodeId> part;
      for (const NodeId id : piece) {
        if (remove.count(id) != 0) part.insert(id);
      }
      if (part.empty()) continue;
      const MarginalizationReport r = Marginalize(graph, part, options);
      report.removed += r.removed;
      report.blanket += r.blanket;
      report.factors_removed += r.factors_removed;
      report.factors_added += r.factors_added;
      report.kld += r.kld;
      report.local_iterations += r.local_iterations;
    }
    report.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return report;
  }
  MarginalTarget target;
  if (options.mean == MarginalizationOptions::Mean::kLocalOptimum) {
    OptimizerOptions local;
    local.function_tolerance = 1e-9;  // small problem: converge fully
    report.local_iterations = Optimize(sub, local).iterations;
    target = ComputeMarginalTarget(sub, remove);
  } else {
    target = ComputeMarginalTarget(graph, remove);
    if (options.mean == MarginalizationOptions::Mean::kCurrentEstimate) target.mean = target.estimate;
  }
  std::vector<RelativeFactor> relatives;
  std::vector<DenseFactor> denses;
  PriorFactor prior;
  bool with_prior = false;
  if (target.blanket.size() == 1) {
    // Only absolute information can remain on a single node, and only if some came from a prior or a
    // dense factor (otherwise the target is zero up to rounding).
    const bool absolute_source = std::any_of(graph.priors().begin(), graph.priors().end(),
                                             [&](const PriorFactor& p) { return remove.count(p.node) != 0; }) ||
                                 !graph.denses().empty();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(Eigen::Matrix3d(target.information));
    if (absolute_source && eig.eigenvalues().minCoeff() > 1e-9 * eig.eigenvalues().maxCoeff()) {
      prior = PriorFactor{target.blanket[0], target.estimate[0], target.information};
      with_prior = true;
    }
  } else if (target.blanket.size() >= 2) {
    if (options.topology == MarginalTopology::kDense) {
      denses.push_back(RecoverDenseFactor(target));
    } else {
      relatives = RecoverTreeFactors(target, ChowLiuTree(target));
    }
    // The KLD of the recovered information: both at the linearization point, the factors' measurements
    // put there too (the move to the mean is not what it measures).
    std::vector<RelativeFactor> relatives_at = relatives;
    std::vector<DenseFactor> denses_at = denses;
    auto at = [&](NodeId id) { return target.estimate[IndexOf(target.blanket, id)]; };
    for (auto& f : relatives_at) f.measurement = Between(at(f.from), at(f.to));
    for (auto& d : denses_at) d.offset.resize(0);  // measured at the estimate already
    report.kld = GaussianKld(target.information, ImpliedInformation(target, relatives_at, denses_at));
  }
  auto touches = [&](const std::vector<NodeId>& ids) {
    return std::any_of(ids.begin(), ids.end(), [&](NodeId id) { return remove.count(id) != 0; });
  };
  for (const auto& f : graph.relatives()) report.factors_removed += touches({f.from, f.to}) ? 1 : 0;
  for (const auto& p : graph.priors()) report.factors_removed += remove.count(p.node) != 0 ? 1 : 0;
  for (const auto& d : graph.denses()) report.factors_removed += touches(d.nodes) ? 1 : 0;
  graph.RemoveNodes(remove);
  for (const auto& f : relatives) graph.AddRelative(f);
  for (auto& d : denses) graph.AddDense(std::move(d));
  if (with_prior) graph.AddPrior(prior);
  report.removed = remove.size();
  report.blanket = target.blanket.size();
  report.factors_added = relatives.size() + denses.size() + (with_prior ? 1 : 0);
  report.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

std::vector<NodeId> SelectAnchors(const PoseGraph& graph, const std::vector<NodeId>& region,
                                  const std::map<NodeId, std::size_t>& features, int count) {
  std::vector<NodeId> nodes;
  for (const NodeId id : region) {
    if (graph.HasNode(id)) nodes.push_back(id);
  }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  if (count <= 0) return {};
  if (static_cast<std::size_t>(count) >= nodes.size()) return nodes;
  const int n = static_cast<int>(nodes.size());
  std::vector<Eigen::Vector2d> p(n);
  std::vector<double> f(n, 0.0);
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  double f_max = 0;
  for (int k = 0; k < n; ++k) {
    const Pose2& pose = graph.node(nodes[k]).pose;
    p[k] = {pose.x, pose.y};
    centroid += p[k] / n;
    const auto it = features.find(nodes[k]);
    f[k] = it == features.end() ? 0.0 : static_cast<double>(it->second);
    f_max = std::max(f_max, f[k]);
  }
  std::vector<double> dist(n);
  for (int k = 0; k < n; ++k) dist[k] = (p[k] - centroid).norm();
  std::vector<bool> chosen(n, false);
  std::vector<NodeId> anchors;
  for (int pick = 0; pick < count; ++pick) {
    int best = -1;
    double best_score = -1;
    for (int k = 0; k < n; ++k) {
      if (chosen[k]) continue;
      const double score = dist[k] * (f_max > 0 ? 0.5 * (1.0 + f[k] / f_max) : 1.0);
      if (score > best_score) best = k, best_score = score;  // strict: ties keep the lower id
    }
    chosen[best] = true;
    anchors.push_back(nodes[best]);
    for (int k = 0; k < n; ++k)
      dist[k] = pick == 0 ? (p[k] - p[best]).norm() : std::min(dist[k], (p[k] - p[best]).norm());
  }
  std::sort(anchors.begin(), anchors.end());
  return anchors;
}

}  // namespace ralc::pose_graph
