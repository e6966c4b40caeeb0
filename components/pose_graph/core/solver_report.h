#pragma once

// Fills an OptimizationReport from a finished Ceres solve (shared by Optimize and OptimizePlain, so that
// `ralc bench pgo` reports both the same way). `graph` must already hold the solved poses.

#include <ceres/ceres.h>

#include <chrono>

#include "components/pose_graph/core/optimizer.h"

namespace ralc::pose_graph {

inline void FinishReport(const ceres::Solver::Summary& summary, const PoseGraph& graph,
                         std::chrono::steady_clock::time_point start, OptimizationReport& report) {
  report.iterations = static_cast<int>(summary.iterations.size()) - 1;
  report.converged = summary.termination_type == ceres::CONVERGENCE;
  report.message = summary.message;
  report.chi2_final = graph.Chi2();
  report.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace ralc::pose_graph
