#include "components/pose_graph/core/initialization.h"

#include <Eigen/SparseCore>
#include <algorithm>
#include <deque>
#include <map>
#include <stdexcept>
#include <unordered_map>

#include "components/pose_graph/core/sparse_cholesky.h"

namespace ralc::pose_graph {

namespace {

std::unordered_map<NodeId, std::vector<std::size_t>> Adjacency(const PoseGraph& graph) {
  std::unordered_map<NodeId, std::vector<std::size_t>> adj;
  for (std::size_t k = 0; k < graph.relatives().size(); ++k) {
    adj[graph.relatives()[k].from].push_back(k);
    adj[graph.relatives()[k].to].push_back(k);
  }
  return adj;
}

// Gauss-Newton normal equations H x = g for linear least squares over one 2-vector per free node, built
// from residuals of the form x_j - A x_i + c (weight W) and priors x_i - m. A fixed endpoint has index -1:
// its value goes into c.
class LinearSystem2 {
 public:
  explicit LinearSystem2(int unknowns) : n_(unknowns), g_(Eigen::VectorXd::Zero(2 * unknowns)) {}

  void AddEdge(int i, int j, const Eigen::Matrix2d& A, const Eigen::Matrix2d& W, const Eigen::Vector2d& c) {
    if (j >= 0) {
      Add(j, j, W);
      g_.segment<2>(2 * j) -= W * c;
    }
    if (i >= 0) {
      Add(i, i, A.transpose() * W * A);
      g_.segment<2>(2 * i) += A.transpose() * W * c;
    }
    if (i >= 0 && j >= 0) {
      Add(i, j, -A.transpose() * W);
      Add(j, i, -W * A);
    }
  }
  void AddPrior(int i, const Eigen::Matrix2d& W, const Eigen::Vector2d& m) {
    Add(i, i, W);
    g_.segment<2>(2 * i) += W * m;
  }
  // std::runtime_error when the system is singular. `solver` keeps its analysis for the next system of
  // the same pattern.
  Eigen::VectorXd Solve(SparseCholesky& solver) const {
    if (!solver.Factorize(2 * n_, triplets_)) throw std::runtime_error("chordal initialization: singular system");
    Eigen::VectorXd x = solver.Solve(g_);  // one column
    if (!x.allFinite()) throw std::runtime_error("chordal initialization: solve failed");
    return x;
  }

 private:
  // Only the upper triangle is kept (the matrix is symmetric).
  void Add(int a, int b, const Eigen::Matrix2d& m) {
    if (a > b) return;
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 2; ++c) {
        if (a < b || r <= c) triplets_.emplace_back(2 * a + r, 2 * b + c, m(r, c));
      }
    }
  }
  int n_;
  Eigen::VectorXd g_;
  std::vector<Eigen::Triplet<double>> triplets_;
};

Eigen::Matrix2d Rot(double a) {
  Eigen::Matrix2d R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return R;
}

}  // namespace

std::vector<std::vector<NodeId>> ConnectedComponents(const PoseGraph& graph) {
  // Union-find over dense node positions (nodes() is ordered by id, so components come out ascending).
  std::vector<NodeId> ids;
  ids.reserve(graph.num_nodes());
  std::unordered_map<NodeId, int> pos;
  pos.reserve(graph.num_nodes());
  for (const auto& [id, n] : graph.nodes()) {
    pos.emplace(id, static_cast<int>(ids.size()));
    ids.push_back(id);
  }
  std::vector<int> parent(ids.size());
  for (std::size_t k = 0; k < parent.size(); ++k) parent[k] = static_cast<int>(k);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  auto unite = [&](NodeId u, NodeId v) {
    const int a = find(pos.at(u)), b = find(pos.at(v));
    if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the root stays the lowest position
  };
  for (const auto& f : graph.relatives()) unite(f.from, f.to);
  for (const auto& d : graph.denses()) {
    for (const NodeId id : d.nodes) unite(d.nodes.front(), id);
  }
  std::vector<int> component(ids.size(), -1);
  std::vector<std::vector<NodeId>> out;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    const int root = find(static_cast<int>(k));
    if (component[root] < 0) {
      component[root] = static_cast<int>(out.size());
      out.emplace_back();
    }
    out[component[root]].push_back(ids[k]);
  }
  return out;
}

std::vector<NodeId> ChooseAnchors(const PoseGraph& graph) {
  std::vector<NodeId> anchors;
  for (const auto& comp : ConnectedComponents(graph)) {
    NodeId a = comp.front();
    for (const NodeId id : comp) {
      if (graph.node(id).fixed) {
        a = id;
        break;
      }
    }
    anchors.push_back(a);
  }
  return anchors;
}

void ChordalInitialization(PoseGraph& graph) {
  // Dense positions of the nodes; the unknowns are the nodes that are neither anchors nor fixed.
  std::vector<Node*> nodes;
  nodes.reserve(graph.num_nodes());
  std::unordered_map<NodeId, int> pos;
  pos.reserve(graph.num_nodes());
  for (const auto& [id, n] : graph.nodes()) {
    pos.emplace(id, static_cast<int>(nodes.size()));
    nodes.push_back(&graph.node(id));
  }
  std::vector<int> unknown(nodes.size(), 0);
  for (std::size_t k = 0; k < nodes.size(); ++k) unknown[k] = nodes[k]->fixed ? -1 : 0;
  for (const NodeId a : ChooseAnchors(graph)) unknown[pos.at(a)] = -1;
  int n = 0;
  for (int& u : unknown) u = u < 0 ? -1 : n++;
  if (n == 0) return;

  // Endpoints of every relative factor as dense positions.
  // Dense marginal factors enter as root -> node edges with their conditional information (the diagonal
  // blocks): overconfident, which only weights the initialization.
  std::vector<RelativeFactor> with_dense;
  if (!graph.denses().empty()) {
    with_dense = graph.relatives();
    for (const auto& d : graph.denses()) {
      const Eigen::MatrixXd info = d.sqrt_information.transpose() * d.sqrt_information;
      for (std::size_t k = 1; k < d.nodes.size(); ++k) {
        RelativeFactor f;
        f.from = d.nodes[0];
        f.to = d.nodes[k];
        f.measurement = d.measurements[k];
        f.information = info.block<3, 3>(3 * k, 3 * k);
        if (IsSymmetricPositiveDefinite(f.information)) with_dense.push_back(f);
      }
    }
  }
  const auto& relatives = graph.denses().empty() ? graph.relatives() : with_dense;
  std::vector<std::pair<int, int>> ends(relatives.size());
  for (std::size_t k = 0; k < relatives.size(); ++k) ends[k] = {pos.at(relatives[k].from), pos.at(relatives[k].to)};

  SparseCholesky solver;  // one analysis for both systems: they share the pattern
  // 1. Rotations as r = (cos, sin): r_j - M(theta_ij) r_i = 0, weighted by the theta information.
  {
    LinearSystem2 sys(n);
    for (std::size_t k = 0; k < relatives.size(); ++k) {
      const auto& f = relatives[k];
      const auto [pi, pj] = ends[k];
      const int i = unknown[pi], j = unknown[pj];
      const Eigen::Matrix2d M = Rot(f.measurement.theta);
      const double ti = nodes[pi]->pose.theta, tj = nodes[pj]->pose.theta;
      Eigen::Vector2d c = Eigen::Vector2d::Zero();
      if (i < 0) c -= M * Eigen::Vector2d(std::cos(ti), std::sin(ti));
      if (j < 0) c += Eigen::Vector2d(std::cos(tj), std::sin(tj));
      sys.AddEdge(i, j, M, f.information(2, 2) * Eigen::Matrix2d::Identity(), c);
    }
    for (const auto& p : graph.priors()) {
      const int i = unknown[pos.at(p.node)];
      if (i < 0) continue;
      sys.AddPrior(i, p.information(2, 2) * Eigen::Matrix2d::Identity(),
                   Eigen::Vector2d(std::cos(p.measurement.theta), std::sin(p.measurement.theta)));
    }
    const Eigen::VectorXd r = sys.Solve(solver);
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      if (unknown[k] >= 0) nodes[k]->pose.theta = std::atan2(r(2 * unknown[k] + 1), r(2 * unknown[k]));
    }
  }

  // 2. Translations with the rotations fixed: t_j - t_i - R_i t_ij = 0, weighted by the xy information
  // rotated into the map frame (the error is expressed in the frame of i composed with the measurement).
  {
    LinearSystem2 sys(n);
    for (std::size_t k = 0; k < relatives.size(); ++k) {
      const auto& f = relatives[k];
      const auto [pi_, pj_] = ends[k];
      const int i = unknown[pi_], j = unknown[pj_];
      const Pose2& pi = nodes[pi_]->pose;
      const Pose2& pj = nodes[pj_]->pose;
      const Eigen::Matrix2d Rphi = Rot(pi.theta + f.measurement.theta);
      const Eigen::Matrix2d W = Rphi * f.information.topLeftCorner<2, 2>() * Rphi.transpose();
      Eigen::Vector2d c = -Rot(pi.theta) * Eigen::Vector2d(f.measurement.x, f.measurement.y);
      if (i < 0) c -= Eigen::Vector2d(pi.x, pi.y);
      if (j < 0) c += Eigen::Vector2d(pj.x, pj.y);
      sys.AddEdge(i, j, Eigen::Matrix2d::Identity(), W, c);
    }
    for (const auto& p : graph.priors()) {
      const int i = unknown[pos.at(p.node)];
      if (i < 0) continue;
      sys.AddPrior(i, p.information.topLeftCorner<2, 2>(), Eigen::Vector2d(p.measurement.x, p.measurement.y));
    }
    const Eigen::VectorXd t = sys.Solve(solver);
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      if (unknown[k] < 0) continue;
      nodes[k]->pose.x = t(2 * unknown[k]);
      nodes[k]->pose.y = t(2 * unknown[k] + 1);
    }
  }
}

void SpanningTreeInitialization(PoseGraph& graph, const std::set<NodeId>& unknown) {
  const auto adj = Adjacency(graph);
  std::set<NodeId> known;
  std::deque<NodeId> queue;
  for (const auto& [id, n] : graph.nodes()) {
    if (unknown.count(id) == 0) {
      known.insert(id);
      queue.push_back(id);
    }
  }
  // A component with no known pose starts at its lowest id, at the origin.
  for (const auto& comp : ConnectedComponents(graph)) {
    bool any = false;
    for (const NodeId id : comp) any = any || known.count(id) != 0;
    if (!any) {
      known.insert(comp.front());
      queue.push_back(comp.front());
      graph.node(comp.front()).pose = Pose2{};
    }
  }
  while (!queue.empty()) {
    const NodeId u = queue.front();
    queue.pop_front();
    auto it = adj.find(u);
    if (it == adj.end()) continue;
    for (const std::size_t k : it->second) {
      const auto& f = graph.relatives()[k];
      const NodeId v = f.from == u ? f.to : f.from;
      if (known.count(v) != 0) continue;
      graph.node(v).pose =
          f.from == u ? graph.node(u).pose * f.measurement : graph.node(u).pose * f.measurement.Inverse();
      known.insert(v);
      queue.push_back(v);
    }
  }
}

}  // namespace ralc::pose_graph
