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

  // 1. Rotations as r = (cos, sin): r_j - M(theta_ij) r_i = 0, weighted by the theta information.
  {
    std::vector<Eigen::Triplet<double>> triplets;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(2 * n);
    auto add_block = [&](int a, int b, const Eigen::Matrix2d& m) {
      for (int r = 0; r < 2; ++r) {
        for (int c = 0; c < 2; ++c) triplets.emplace_back(2 * a + r, 2 * b + c, m(r, c));
      }
    };
    for (const auto& f : graph.relatives()) {
      const double w = f.information(2, 2);
      const double c = std::cos(f.measurement.theta), s = std::sin(f.measurement.theta);
      Eigen::Matrix2d M;
      M << c, -s, s, c;
      // Residual = r_j - M r_i; Jacobians Jj = I, Ji = -M. Normal equations: H += J^T w J, g -= J^T w r0.
      const auto ii = index.find(f.from), jj = index.find(f.to);
      const Pose2& pi = graph.node(f.from).pose;
      const Pose2& pj = graph.node(f.to).pose;
      const Eigen::Vector2d ri_fixed(std::cos(pi.theta), std::sin(pi.theta));
      const Eigen::Vector2d rj_fixed(std::cos(pj.theta), std::sin(pj.theta));
      const bool i_free = ii != index.end(), j_free = jj != index.end();
      // Constant part of the residual from fixed endpoints.
      Eigen::Vector2d r0 = Eigen::Vector2d::Zero();
      if (!i_free) r0 -= M * ri_fixed;
      if (!j_free) r0 += rj_fixed;
      if (j_free) {
        add_block(jj->second, jj->second, w * Eigen::Matrix2d::Identity());
        g.segment<2>(2 * jj->second) -= w * r0;
      }
      if (i_free) {
        add_block(ii->second, ii->second, w * M.transpose() * M);
        g.segment<2>(2 * ii->second) += w * M.transpose() * r0;
      }
      if (i_free && j_free) {
        add_block(ii->second, jj->second, -w * M.transpose());
        add_block(jj->second, ii->second, -w * M);
      }
    }
    for (const auto& p : graph.priors()) {
      const auto it = index.find(p.node);
      if (it == index.end()) continue;
      const double w = p.information(2, 2);
      add_block(it->second, it->second, w * Eigen::Matrix2d::Identity());
      g.segment<2>(2 * it->second) += w * Eigen::Vector2d(std::cos(p.measurement.theta), std::sin(p.measurement.theta));
    }
    Eigen::SparseMatrix<double> H(2 * n, 2 * n);
    H.setFromTriplets(triplets.begin(), triplets.end());
    const Eigen::VectorXd r = SolveSpd(H, g);
    for (const auto& [id, k] : index) graph.node(id).pose.theta = std::atan2(r(2 * k + 1), r(2 * k));
  }

  // 2. Translations with the rotations fixed: t_j - t_i - R_i t_ij = 0, weighted by the xy information
  // rotated into the map frame (the error is expressed in the frame of i composed with the measurement).
  {
    std::vector<Eigen::Triplet<double>> triplets;
    Eigen::VectorXd g = Eigen::VectorXd::Zero(2 * n);
    auto add_block = [&](int a, int b, const Eigen::Matrix2d& m) {
      for (int r = 0; r < 2; ++r) {
        for (int c = 0; c < 2; ++c) triplets.emplace_back(2 * a + r, 2 * b + c, m(r, c));
      }
    };
    for (const auto& f : graph.relatives()) {
      const Pose2& pi = graph.node(f.from).pose;
      const Pose2& pj = graph.node(f.to).pose;
      Eigen::Matrix2d Ri;
      Ri << std::cos(pi.theta), -std::sin(pi.theta), std::sin(pi.theta), std::cos(pi.theta);
      // The information weighs e_xy = R(theta_i + theta_z)^T (t_j - t_i - R_i t_z): rotate it by both.
      const double phi = pi.theta + f.measurement.theta;
      Eigen::Matrix2d Rphi;
      Rphi << std::cos(phi), -std::sin(phi), std::sin(phi), std::cos(phi);
      const Eigen::Matrix2d W = Rphi * f.information.topLeftCorner<2, 2>() * Rphi.transpose();
      const Eigen::Vector2d d = Ri * Eigen::Vector2d(f.measurement.x, f.measurement.y);
      const auto ii = index.find(f.from), jj = index.find(f.to);
      const bool i_free = ii != index.end(), j_free = jj != index.end();
      Eigen::Vector2d r0 = -d;
      if (!i_free) r0 -= Eigen::Vector2d(pi.x, pi.y);
      if (!j_free) r0 += Eigen::Vector2d(pj.x, pj.y);
      if (j_free) {
        add_block(jj->second, jj->second, W);
        g.segment<2>(2 * jj->second) -= W * r0;
      }
      if (i_free) {
        add_block(ii->second, ii->second, W);
        g.segment<2>(2 * ii->second) += W * r0;
      }
      if (i_free && j_free) {
        add_block(ii->second, jj->second, -W);
        add_block(jj->second, ii->second, -W);
      }
    }
    for (const auto& p : graph.priors()) {
      const auto it = index.find(p.node);
      if (it == index.end()) continue;
      const Eigen::Matrix2d W = p.information.topLeftCorner<2, 2>();
      add_block(it->second, it->second, W);
      g.segment<2>(2 * it->second) += W * Eigen::Vector2d(p.measurement.x, p.measurement.y);
    }
    Eigen::SparseMatrix<double> H(2 * n, 2 * n);
    H.setFromTriplets(triplets.begin(), triplets.end());
    const Eigen::VectorXd t = SolveSpd(H, g);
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
