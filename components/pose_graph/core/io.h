#pragma once

// g2o (VERTEX_SE2 / EDGE_SE2 / FIX) and TORO (VERTEX2 / EDGE2) pose graph files. The information order
// differs: g2o lists the upper triangle row by row (xx xy xt yy yt tt), TORO lists xx xy yy tt xt yt.
// Files with edges only are valid: nodes are created at the origin and marked as having no estimate.
// A malformed or unknown line is an InputError with its line number.

#include <cstdint>
#include <set>
#include <string>
#include <vector>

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

// One row of a run's keyframes.csv (docs/evaluation.md): `id,stamp_ns,x,y,yaw`, written by pose_graph
// (the optimized poses) and by the reference mapper (the ground-truth poses it used).
struct KeyframeRow {
  NodeId id = 0;
  std::int64_t stamp_ns = 0;
  Pose2 pose;
};
// The whole file's text, header first.
std::string KeyframesCsv(const std::vector<KeyframeRow>& rows);

}  // namespace ralc::pose_graph
