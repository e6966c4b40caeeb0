#include "components/pose_graph/core/io.h"

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "components/common/core/errors.h"

namespace ralc::pose_graph {

using common::InputError;

namespace {

// Reads exactly `n` numbers from the rest of the line; InputError otherwise.
std::vector<double> Numbers(std::istringstream& ss, int n, const std::string& name, int line, const std::string& tag) {
  std::vector<double> v(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    std::string tok;
    if (!(ss >> tok)) {
      throw InputError(name, "", tag + " needs " + std::to_string(n) + " numbers, got " + std::to_string(i), line);
    }
    try {
      std::size_t used = 0;
      v[static_cast<std::size_t>(i)] = std::stod(tok, &used);
      if (used != tok.size()) throw std::invalid_argument(tok);
    } catch (const std::exception&) {
      throw InputError(name, "", tag + ": not a number: '" + tok + "'", line);
    }
    if (!std::isfinite(v[static_cast<std::size_t>(i)]))
      throw InputError(name, "", tag + ": not finite: '" + tok + "'", line);
  }
  std::string extra;
  if (ss >> extra)
    throw InputError(name, "", tag + ": unexpected '" + extra + "' after " + std::to_string(n) + " numbers", line);
  return v;
}

NodeId Id(std::istringstream& ss, const std::string& name, int line, const std::string& tag) {
  std::string tok;
  if (!(ss >> tok)) throw InputError(name, "", tag + ": missing node id", line);
  try {
    std::size_t used = 0;
    const long long v = std::stoll(tok, &used);
    if (used == tok.size() && v >= 0) return static_cast<NodeId>(v);
  } catch (const std::exception&) {
  }
  throw InputError(name, "", tag + ": bad node id '" + tok + "'", line);
}

void EnsureNode(LoadedGraph& g, NodeId id) {
  if (!g.graph.HasNode(id)) {
    g.graph.AddNode(id, Pose2{});
    g.without_estimate.insert(id);
  }
}

}  // namespace

LoadedGraph ReadGraph(std::istream& in, const std::string& name) {
  LoadedGraph g;
  bool format_known = false;
  std::vector<std::pair<int, RelativeFactor>> edges;  // added after all vertices: vertices may come later
  std::vector<std::pair<int, NodeId>> fixes;
  std::string text;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    std::istringstream ss(text);
    std::string tag;
    if (!(ss >> tag) || tag[0] == '#') continue;
    const bool g2o = tag == "VERTEX_SE2" || tag == "EDGE_SE2" || tag == "FIX";
    const bool toro = tag == "VERTEX2" || tag == "EDGE2";
    if (!g2o && !toro) throw InputError(name, "", "unknown record '" + tag + "' (expected g2o SE2 or TORO 2D)", line);
    const GraphFormat f = g2o ? GraphFormat::kG2o : GraphFormat::kToro;
    if (!format_known) {
      g.format = f;
      format_known = true;
    } else if (f != g.format) {
      throw InputError(name, "", "mixes g2o and TORO records", line);
    }
    if (tag == "VERTEX_SE2" || tag == "VERTEX2") {
      const NodeId id = Id(ss, name, line, tag);
      const auto v = Numbers(ss, 3, name, line, tag);
      if (g.graph.HasNode(id) && g.without_estimate.count(id) == 0) {
        throw InputError(name, "", tag + ": node " + std::to_string(id) + " defined twice", line);
      }
      g.graph.AddNode(id, Pose2{v[0], v[1], WrapAngle(v[2])});
      g.without_estimate.erase(id);
    } else if (tag == "FIX") {
      fixes.emplace_back(line, Id(ss, name, line, tag));
    } else {
      RelativeFactor e;
      e.from = Id(ss, name, line, tag);
      e.to = Id(ss, name, line, tag);
      const auto v = Numbers(ss, 9, name, line, tag);
      e.measurement = Pose2{v[0], v[1], WrapAngle(v[2])};
      Eigen::Matrix3d I;
      if (tag == "EDGE_SE2") {  // xx xy xt yy yt tt
        I << v[3], v[4], v[5], v[4], v[6], v[7], v[5], v[7], v[8];
      } else {  // xx xy yy tt xt yt
        I << v[3], v[4], v[7], v[4], v[5], v[8], v[7], v[8], v[6];
      }
      e.information = I;
      if (!IsSymmetricPositiveDefinite(I))
        throw InputError(name, "", tag + ": information is not positive definite", line);
      if (e.from == e.to) throw InputError(name, "", tag + ": edge from a node to itself", line);
      edges.emplace_back(line, e);
    }
  }
  if (!format_known) throw InputError(name, "", "no vertices or edges");
  for (auto& [l, e] : edges) {
    EnsureNode(g, e.from);
    EnsureNode(g, e.to);
    // Consecutive ids are odometry; anything else closes a loop (for reporting and robust kernels).
    e.kind = (e.to == e.from + 1 || e.from == e.to + 1) ? FactorKind::kOdometry : FactorKind::kLoopClosure;
    g.graph.AddRelative(e);
  }
  for (const auto& [l, id] : fixes) {
    if (!g.graph.HasNode(id)) throw InputError(name, "", "FIX of unknown node " + std::to_string(id), l);
    g.graph.node(id).fixed = true;
  }
  return g;
}

LoadedGraph ReadGraphFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open file");
  return ReadGraph(in, path);
}

void WriteGraph(const PoseGraph& graph, std::ostream& out, GraphFormat format) {
  const bool g2o = format == GraphFormat::kG2o;
  if (!graph.priors().empty() || !graph.denses().empty()) {
    throw InputError("", "",
                     std::string(g2o ? "g2o" : "TORO") +
                         " files here hold relative factors only: this graph has priors or dense "
                         "marginal factors (use the tree topology, or the checkpoint format)");
  }
  out << std::setprecision(17);
  for (const auto& [id, n] : graph.nodes()) {
    out << (g2o ? "VERTEX_SE2 " : "VERTEX2 ") << id << ' ' << n.pose.x << ' ' << n.pose.y << ' ' << n.pose.theta
        << '\n';
  }
  for (const auto& f : graph.relatives()) {
    const auto& m = f.measurement;
    const auto& I = f.information;
    out << (g2o ? "EDGE_SE2 " : "EDGE2 ") << f.from << ' ' << f.to << ' ' << m.x << ' ' << m.y << ' ' << m.theta << ' ';
    if (g2o) {
      out << I(0, 0) << ' ' << I(0, 1) << ' ' << I(0, 2) << ' ' << I(1, 1) << ' ' << I(1, 2) << ' ' << I(2, 2) << '\n';
    } else {
      out << I(0, 0) << ' ' << I(0, 1) << ' ' << I(1, 1) << ' ' << I(2, 2) << ' ' << I(0, 2) << ' ' << I(1, 2) << '\n';
    }
  }
  if (g2o) {
    for (const auto& [id, n] : graph.nodes()) {
      if (n.fixed) out << "FIX " << id << '\n';
    }
  }
}

void WriteGraphFile(const PoseGraph& graph, const std::string& path, GraphFormat format) {
  std::ofstream out(path);
  if (!out) throw InputError(path, "", "cannot write file");
  WriteGraph(graph, out, format);
}

std::string KeyframesCsv(const std::vector<KeyframeRow>& rows) {
  std::string csv = "id,stamp_ns,x,y,yaw\n";
  char line[160];
  for (const auto& r : rows) {
    std::snprintf(line, sizeof(line), "%llu,%lld,%.9g,%.9g,%.9g\n", static_cast<unsigned long long>(r.id),
                  static_cast<long long>(r.stamp_ns), r.pose.x, r.pose.y, r.pose.theta);
    csv += line;
  }
  return csv;
}

}  // namespace ralc::pose_graph
