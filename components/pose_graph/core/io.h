#pragma once

// g2o (VERTEX_SE2 / EDGE_SE2 / FIX) and TORO (VERTEX2 / EDGE2) pose graph files. The information order
// differs: g2o lists the upper triangle row by row (xx xy xt yy yt tt), TORO lists xx xy yy tt xt yt.
// Files with edges only are valid: nodes are created at the origin and marked as having no estimate.
// A malformed or unknown line is an InputError with its line number.

#include <set>
#include <string>

#include "components/pose_graph/core/graph.h"

namespace ralc::pose_graph {

enum class GraphFormat { kG2o, kToro };

struct LoadedGraph {
  PoseGraph graph;
  GraphFormat format = GraphFormat::kG2o;
  std::set<NodeId> without_estimate;  // nodes that had no vertex line
};

// Reads a file; the format is detected from its first record.
LoadedGraph ReadGraphFile(const std::string& path);
LoadedGraph ReadGraph(std::istream& in, const std::string& name);

// InputError for graphs with priors or dense factors (neither format holds them here).
void WriteGraphFile(const PoseGraph& graph, const std::string& path, GraphFormat format);
void WriteGraph(const PoseGraph& graph, std::ostream& out, GraphFormat format);

}  // namespace ralc::pose_graph
