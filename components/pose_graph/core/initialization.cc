#include "components/pose_graph/core/initialization.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <deque>
#include <map>
#include <stdexcept>
#include <unordered_map>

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

// Solves H x = g with a sparse Cholesky factorization; std::runtime_error when H is singular.
Eigen::VectorXd SolveSpd(const Eigen::SparseMatrix<double>& H, const Eigen::VectorXd& g) {
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(H);
  if (ldlt.info() != Eigen::Success) throw std::runtime_error("chordal initialization: singular system");
  Eigen::VectorXd x = ldlt.solve(g);
  if (ldlt.info() != Eigen::Success || !x.allFinite()) throw std::runtime_error("chordal initialization: solve failed");
  return x;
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
  Eigen::VectorXd Solve() const {
    Eigen::SparseMatrix<double> H(2 * n_, 2 * n_);
    H.setFromTriplets(triplets_.begin(), triplets_.end());
    return SolveSpd(H, g_);
  }

 private:
  void Add(int a, int b, const Eigen::Matrix2d& m) {
    for (int r = 0; r < 2; ++r) {
      for (int c = 0; c < 2; ++c) triplets_.emplace_back(2 * a + r, 2 * b + c, m(r, c));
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
  const auto adj = Adjacency(graph);
  std::set<NodeId> seen;
  std::vector<std::vector<NodeId>> out;
  for (const auto& [id, n] : graph.nodes()) {
    if (seen.count(id) != 0) continue;
    std::vector<NodeId> comp;
    std::deque<NodeId> queue{id};
    seen.insert(id);
    while (!queue.empty()) {
      const NodeId u = queue.front();
      queue.pop_front();
      comp.push_back(u);
      auto it = adj.find(u);
      if (it == adj.end()) continue;
      for (const std::size_t k : it->second) {
        const auto& f = graph.relatives()[k];
        const NodeId v = f.from == u ? f.to : f.from;
        if (seen.insert(v).second) queue.push_back(v);
      }
    }
    std::sort(comp.begin(), comp.end());
    out.push_back(std::move(comp));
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
  std::set<NodeId> fixed;
  for (const NodeId a : ChooseAnchors(graph)) fixed.insert(a);
  for (const auto& [id, n] : graph.nodes()) {
    if (n.fixed) fixed.insert(id);
  }
  // Unknown index per free node.
  std::map<NodeId, int> index;
  for (const auto& [id, n] : graph.nodes()) {
    if (fixed.count(id) == 0) index.emplace(id, static_cast<int>(index.size()));
  }
  const int n = static_cast<int>(index.size());
  if (n == 0) return;

  auto free_index = [&](NodeId id) {
    auto it = index.find(id);
    return it == index.end() ? -1 : it->second;
  };

  // 1. Rotations as r = (cos, sin): r_j - M(theta_ij) r_i = 0, weighted by the theta information.
  {
    LinearSystem2 sys(n);
    for (const auto& f : graph.relatives()) {
      const int i = free_index(f.from), j = free_index(f.to);
      const Eigen::Matrix2d M = Rot(f.measurement.theta);
      const double ti = graph.node(f.from).pose.theta, tj = graph.node(f.to).pose.theta;
      Eigen::Vector2d c = Eigen::Vector2d::Zero();
      if (i < 0) c -= M * Eigen::Vector2d(std::cos(ti), std::sin(ti));
      if (j < 0) c += Eigen::Vector2d(std::cos(tj), std::sin(tj));
      sys.AddEdge(i, j, M, f.information(2, 2) * Eigen::Matrix2d::Identity(), c);
    }
    for (const auto& p : graph.priors()) {
      const int i = free_index(p.node);
      if (i < 0) continue;
      sys.AddPrior(i, p.information(2, 2) * Eigen::Matrix2d::Identity(),
                   Eigen::Vector2d(std::cos(p.measurement.theta), std::sin(p.measurement.theta)));
    }
    const Eigen::VectorXd r = sys.Solve();
    for (const auto& [id, k] : index) graph.node(id).pose.theta = std::atan2(r(2 * k + 1), r(2 * k));
  }

  // 2. Translations with the rotations fixed: t_j - t_i - R_i t_ij = 0, weighted by the xy information
  // rotated into the map frame (the error is expressed in the frame of i composed with the measurement).
  {
    LinearSystem2 sys(n);
    for (const auto& f : graph.relatives()) {
      const int i = free_index(f.from), j = free_index(f.to);
      const Pose2& pi = graph.node(f.from).pose;
      const Pose2& pj = graph.node(f.to).pose;
      const Eigen::Matrix2d Rphi = Rot(pi.theta + f.measurement.theta);
      const Eigen::Matrix2d W = Rphi * f.information.topLeftCorner<2, 2>() * Rphi.transpose();
      Eigen::Vector2d c = -Rot(pi.theta) * Eigen::Vector2d(f.measurement.x, f.measurement.y);
      if (i < 0) c -= Eigen::Vector2d(pi.x, pi.y);
      if (j < 0) c += Eigen::Vector2d(pj.x, pj.y);
      sys.AddEdge(i, j, Eigen::Matrix2d::Identity(), W, c);
    }
    for (const auto& p : graph.priors()) {
      const int i = free_index(p.node);
      if (i < 0) continue;
      sys.AddPrior(i, p.information.topLeftCorner<2, 2>(), Eigen::Vector2d(p.measurement.x, p.measurement.y));
    }
    const Eigen::VectorXd t = sys.Solve();
    for (const auto& [id, k] : index) {
      graph.node(id).pose.x = t(2 * k);
      graph.node(id).pose.y = t(2 * k + 1);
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
