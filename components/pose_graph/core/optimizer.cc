#include "components/pose_graph/core/optimizer.h"

#include <ceres/ceres.h>

#include <chrono>
#include <memory>
#include <set>
#include <unordered_map>

#include "components/pose_graph/core/initialization.h"
#include "components/pose_graph/core/relative_pose_cost.h"
#include "components/pose_graph/core/solver_report.h"

namespace ralc::pose_graph {

using common::config::Range;

const common::config::Schema<OptimizerOptions>& OptimizerOptions::Schema() {
  static const auto schema =
      common::config::Schema<OptimizerOptions>()
          .Field("max_iterations", &OptimizerOptions::max_iterations, "iteration limit", Range<int>{1, 100000})
          .Field("function_tolerance", &OptimizerOptions::function_tolerance, "relative cost decrease to stop",
                 Range<double>{0.0, 1.0})
          .Field("gradient_tolerance", &OptimizerOptions::gradient_tolerance, "gradient norm to stop",
                 Range<double>{0.0, 1.0})
          .Field("parameter_tolerance", &OptimizerOptions::parameter_tolerance, "relative step size to stop",
                 Range<double>{0.0, 1.0})
          .Field("initial_trust_region_radius", &OptimizerOptions::initial_trust_region_radius,
                 "initial trust region (large: Gauss-Newton-like)", Range<double>{1e-6, 1e16})
          .Field("num_threads", &OptimizerOptions::num_threads, "threads for Jacobians and factorization",
                 Range<int>{1, 64});
  return schema;
}

namespace {

// (x, y, theta) of every node, in a stable block per node.
struct PoseBlock {
  double v[3];
};

ceres::LossFunction* MakeLoss(const RelativeFactor& f) {
  // Ceres' losses act on the squared whitened norm s; the kernel width is in units of the norm.
  switch (f.kernel) {
    case RobustKernel::kNone: return nullptr;
    case RobustKernel::kHuber: return new ceres::HuberLoss(f.kernel_width);
    case RobustKernel::kCauchy: return new ceres::CauchyLoss(f.kernel_width);
  }
  return nullptr;
}

// A prior: e = (Z^-1 T) as (x, y, theta).
struct PriorAutoDiff {
  PriorAutoDiff(const Pose2& m, const Eigen::Matrix3d& info) : rel(Pose2{}, info), z(m) {}
  template <class T>
  bool operator()(const T* p, T* residual) const {
    // Z^-1 T = pose of T in Z's frame: the relative residual from Z (as a constant) to T with identity.
    const T zi[3] = {T(z.x), T(z.y), T(z.theta)};
    return rel(zi, p, residual);
  }
  RelativePoseAutoDiff rel;
  Pose2 z;
};

// The Ceres problem of a graph: one (x, y, theta) block per node, the gauge held constant.
struct BuiltProblem {
  std::unordered_map<NodeId, PoseBlock> blocks;
  std::unique_ptr<ceres::Problem> problem;
};

BuiltProblem Build(const PoseGraph& graph) {
  BuiltProblem b;
  b.blocks.reserve(graph.num_nodes());
  for (const auto& [id, n] : graph.nodes()) b.blocks[id] = PoseBlock{{n.pose.x, n.pose.y, n.pose.theta}};
  ceres::Problem::Options popt;
  popt.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  popt.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  // PoseGraph already guarantees what Ceres would check per residual block (endpoints exist, no block
  // twice in one factor, sizes): skip the checks.
  popt.disable_all_safety_checks = true;
  b.problem = std::make_unique<ceres::Problem>(popt);
  for (const auto& f : graph.relatives()) {
    b.problem->AddResidualBlock(new RelativePoseCost(f.measurement, f.information), MakeLoss(f), b.blocks[f.from].v,
                                b.blocks[f.to].v);
  }
  for (const auto& p : graph.priors()) {
    b.problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<PriorAutoDiff, 3, 3>(new PriorAutoDiff(p.measurement, p.information)), nullptr,
        b.blocks[p.node].v);
  }
  for (const auto& d : graph.denses()) {
    std::vector<double*> params;
    for (const NodeId id : d.nodes) params.push_back(b.blocks[id].v);
    b.problem->AddResidualBlock(new DenseMarginalCost(d.measurements, d.sqrt_information, d.offset), nullptr, params);
  }
  std::set<NodeId> constant;
  for (const auto& [id, n] : graph.nodes()) {
    if (n.fixed) constant.insert(id);
  }
  // Without priors the graph has a free gauge per component: hold its anchor. (A dense marginal factor
  // may carry absolute information too; its component is anchored all the same, which is exact when
  // it does not and holds one pose where it does.)
  if (graph.priors().empty()) {
    for (const NodeId a : ChooseAnchors(graph)) constant.insert(a);
  }
  for (const NodeId id : constant) {
    if (b.problem->HasParameterBlock(b.blocks[id].v)) b.problem->SetParameterBlockConstant(b.blocks[id].v);
  }
  return b;
}

}  // namespace

OptimizationReport Optimize(PoseGraph& graph, const OptimizerOptions& options) {
  const SolveStart t0;
  OptimizationReport report;
  report.chi2_initial = graph.Chi2();
  BuiltProblem built = Build(graph);
  auto& blocks = built.blocks;
  ceres::Problem& problem = *built.problem;
  if (problem.NumResidualBlocks() == 0) {
    report.converged = true;
    report.chi2_final = report.chi2_initial;
    report.message = "no factors";
    return report;
  }

  ceres::Solver::Options sopt;
  sopt.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  sopt.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  sopt.minimizer_type = ceres::TRUST_REGION;
  sopt.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  sopt.initial_trust_region_radius = options.initial_trust_region_radius;
  sopt.max_num_iterations = options.max_iterations;
  sopt.function_tolerance = options.function_tolerance;
  sopt.gradient_tolerance = options.gradient_tolerance;
  sopt.parameter_tolerance = options.parameter_tolerance;
  sopt.num_threads = options.num_threads;
  sopt.logging_type = options.details ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  sopt.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(sopt, &problem, &summary);

  for (auto& [id, n] : graph.nodes()) {
    (void)n;
    const PoseBlock& b = blocks.at(id);
    graph.node(id).pose = Pose2{b.v[0], b.v[1], WrapAngle(b.v[2])};
  }
  FinishReport(summary, graph, t0, report, options.details);
  return report;
}

CovarianceResult ComputeCovariances(const PoseGraph& graph, const CovarianceQuery& query) {
  const auto t0 = std::chrono::steady_clock::now();
  CovarianceResult result;
  BuiltProblem built = Build(graph);
  ceres::Covariance::Options copt;
  copt.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  copt.algorithm_type = ceres::SPARSE_QR;
  copt.apply_loss_function = true;
  ceres::Covariance covariance(copt);
  std::set<std::pair<const double*, const double*>> wanted;
  auto block = [&](NodeId id) -> const double* { return built.blocks.at(id).v; };
  auto variable = [&](NodeId id) {
    return built.problem->HasParameterBlock(block(id)) && !built.problem->IsParameterBlockConstant(block(id));
  };
  auto want = [&](NodeId a, NodeId b) {
    if (!variable(a) || !variable(b)) return;
    const double* pa = block(a);
    const double* pb = block(b);
    if (pa > pb) std::swap(pa, pb);
    wanted.emplace(pa, pb);
  };
  for (const NodeId id : query.nodes) want(id, id);
  for (const auto& [a, b] : query.pairs) {
    want(a, a);
    want(b, b);
    want(a, b);
  }
  std::vector<std::pair<const double*, const double*>> list(wanted.begin(), wanted.end());
  if (!list.empty() && !covariance.Compute(list, built.problem.get())) return result;
  auto get = [&](NodeId a, NodeId b) -> Eigen::Matrix3d {
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> m = Eigen::Matrix3d::Zero();
    if (!variable(a) || !variable(b)) return m;  // the gauge: known exactly
    covariance.GetCovarianceBlock(block(a), block(b), m.data());
    return m;
  };
  for (const NodeId id : query.nodes) result.marginals[id] = get(id, id);
  for (const auto& [a, b] : query.pairs) {
    Eigen::Matrix<double, 6, 6> j;
    j.topLeftCorner<3, 3>() = get(a, a);
    j.bottomRightCorner<3, 3>() = get(b, b);
    j.topRightCorner<3, 3>() = get(a, b);
    j.bottomLeftCorner<3, 3>() = j.topRightCorner<3, 3>().transpose();
    result.joints[{a, b}] = j;
  }
  result.ok = true;
  result.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace ralc::pose_graph
