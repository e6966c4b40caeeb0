#include "components/pose_graph/core/plain_solver.h"

#include <ceres/ceres.h>

#include <chrono>
#include <unordered_map>

#include "components/pose_graph/core/initialization.h"
#include "components/pose_graph/core/relative_pose_cost.h"
#include "components/pose_graph/core/solver_report.h"

namespace ralc::pose_graph {

OptimizationReport OptimizePlain(PoseGraph& graph) {
  const SolveStart t0;
  OptimizationReport report;
  report.chi2_initial = graph.Chi2();
  std::unordered_map<NodeId, std::array<double, 3>> blocks;
  for (const auto& [id, n] : graph.nodes()) blocks[id] = {n.pose.x, n.pose.y, n.pose.theta};
  ceres::Problem problem;
  for (const auto& f : graph.relatives()) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<RelativePoseAutoDiff, 3, 3, 3>(
                                 new RelativePoseAutoDiff(f.measurement, f.information)),
                             nullptr, blocks[f.from].data(), blocks[f.to].data());
  }
  for (const NodeId a : ChooseAnchors(graph)) {
    if (problem.HasParameterBlock(blocks[a].data())) problem.SetParameterBlockConstant(blocks[a].data());
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.max_num_iterations = 500;  // the default 50 does not reach the optimum on every dataset
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  for (auto& [id, b] : blocks) graph.node(id).pose = Pose2{b[0], b[1], WrapAngle(b[2])};
  FinishReport(summary, graph, t0, report);
  return report;
}

}  // namespace ralc::pose_graph
