#pragma once

// The reference formulation `ralc bench pgo` compares against, in the style of Ceres'
// examples/slam/pose_graph_2d: automatic differentiation of the same error term, default solver options
// (Levenberg-Marquardt) but SPARSE_NORMAL_CHOLESKY, gauge at the same anchors.

#include "components/pose_graph/core/optimizer.h"

namespace ralc::pose_graph {

OptimizationReport OptimizePlain(PoseGraph& graph);

}  // namespace ralc::pose_graph
