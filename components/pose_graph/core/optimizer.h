#pragma once

// Nonlinear least squares on a pose graph with Ceres: analytic Jacobians, sparse normal Cholesky
// (SuiteSparse), a trust region that starts wide (Gauss-Newton steps from a good initialization), the gauge
// fixed at one anchor per connected component (and every fixed node), robust kernels where factors ask
// for them. Warm-started from the graph's current estimate: call it again after adding nodes and factors.

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "components/common/core/config.h"
#include "components/pose_graph/core/graph.h"

namespace ralc::pose_graph {

struct OptimizerOptions {
  int max_iterations = 500;
  // Stop when one successful step lowers the cost by less than this fraction. From a chordal start the
  // iterations contract fast; the cost still to gain after such a step is a few times this fraction, far
  // inside the 0.1% chi2 tolerance of the benchmarks (a tighter value crawls along flat valleys, e.g. on
  // INTEL, for no visible gain).
  double function_tolerance = 1e-5;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-8;
  // Large: the first steps are nearly Gauss-Newton (a smaller radius damps the long, low-stiffness modes
  // of a pose chain and costs iterations); a rejected step shrinks it.
  double initial_trust_region_radius = 1e9;
  int num_threads = 1;
  bool details = false;  // fill OptimizationReport::details with the solver's full report

  static const common::config::Schema<OptimizerOptions>& Schema();
};

struct OptimizationReport {
  int iterations = 0;
  double chi2_initial = 0;
  double chi2_final = 0;
  double time_s = 0;      // the solve (problem set-up included), not file parsing; wall clock
  double cpu_time_s = 0;  // the same on the solving thread's CPU clock (load-independent)
  bool converged = false;
  std::string message;
  std::string details;  // the solver's full report (per-iteration costs, time split), when asked for
};

OptimizationReport Optimize(PoseGraph& graph, const OptimizerOptions& options = {});

// Marginal covariances at the graph's current estimate (the linearization point), with the gauge held as
// in Optimize (anchors and fixed nodes have zero covariance). Ceres Covariance on SuiteSparse.
struct CovarianceQuery {
  std::vector<NodeId> nodes;                     // 3x3 marginals
  std::vector<std::pair<NodeId, NodeId>> pairs;  // 6x6 joint marginals over (pose a, pose b)
};
struct CovarianceResult {
  std::map<NodeId, Eigen::Matrix3d> marginals;
  std::map<std::pair<NodeId, NodeId>, Eigen::Matrix<double, 6, 6>> joints;
  bool ok = false;
  double time_s = 0;
};
CovarianceResult ComputeCovariances(const PoseGraph& graph, const CovarianceQuery& query);

}  // namespace ralc::pose_graph
