#pragma once

// Fills an OptimizationReport from a finished Ceres solve (shared by Optimize and OptimizePlain, so that
// `ralc bench pgo` reports both the same way). `graph` must already hold the solved poses.

#include <ceres/ceres.h>
#include <time.h>

#include <chrono>
#include <cstdio>

#include "components/pose_graph/core/optimizer.h"

namespace ralc::pose_graph {

// CPU time of the calling thread (the solver runs on it with num_threads 1): unlike the wall clock, it
// does not grow when other processes share the cores.
inline double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// When a solve started, on both clocks.
struct SolveStart {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  double cpu_s = ThreadCpuSeconds();
};

inline void FinishReport(const ceres::Solver::Summary& summary, const PoseGraph& graph, const SolveStart& start,
                         OptimizationReport& report, bool want_details = false) {
  report.iterations = static_cast<int>(summary.iterations.size()) - 1;
  report.converged = summary.termination_type == ceres::CONVERGENCE;
  report.message = summary.message;
  if (want_details) {
    report.details.clear();
    char line[160];
    for (const auto& it : summary.iterations) {
      std::snprintf(line, sizeof line, "iter %3d  cost %.9e  change %+.3e  |step| %.2e  radius %.2e  %s  %.4f s\n",
                    it.iteration, it.cost, it.cost_change, it.step_norm, it.trust_region_radius,
                    it.step_is_successful ? "ok  " : "fail", it.cumulative_time_in_seconds);
      report.details += line;
    }
    report.details += summary.FullReport();
  }
  report.chi2_final = graph.Chi2();
  report.time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start.wall).count();
  report.cpu_time_s = ThreadCpuSeconds() - start.cpu_s;
}

}  // namespace ralc::pose_graph
