// `ralc bench marginalize FILE`: optimization time before and after marginalizing most nodes of a pose
// graph region by region (square cells, a few anchors kept per cell), with the KLD of every marginalization.
#include <chrono>
#include <cmath>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "components/cli/commands.h"
#include "components/common/core/errors.h"
#include "components/pose_graph/core/initialization.h"
#include "components/pose_graph/core/io.h"
#include "components/pose_graph/core/marginalization.h"
#include "components/pose_graph/core/optimizer.h"

namespace ralc::cli {
namespace {

struct BenchMargFlags {
  std::string file;
  double cell = 10.0;
  int anchors = 2;
  int max_cells = 0;  // 0: all
  std::vector<std::string> topologies = {"tree", "dense"};
  bool json = false;
  std::string mean = "linearized";
};

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Chordal initialization + optimization, best of three (the graph keeps the last result).
struct Timed {
  double time_s = 1e30;
  pose_graph::OptimizationReport report;
};
Timed OptimizeFromChordal(pose_graph::PoseGraph& graph) {
  Timed best;
  const pose_graph::PoseGraph start = graph;
  for (int k = 0; k < 3; ++k) {
    graph = start;
    const auto t0 = Clock::now();
    pose_graph::ChordalInitialization(graph);
    const auto r = pose_graph::Optimize(graph);
    const double t = Seconds(t0);
    if (t < best.time_s) best.time_s = t, best.report = r;
  }
  return best;
}

int RunBenchMarginalizeOrThrow(const BenchMargFlags& flags);

int RunBenchMarginalize(const BenchMargFlags& flags) {
  try {
    return RunBenchMarginalizeOrThrow(flags);
  } catch (const std::exception& e) {
    std::cerr << "ralc bench marginalize: failed: " << e.what() << std::endl;
    return common::kExitFailure;
  }
}

int RunBenchMarginalizeOrThrow(const BenchMargFlags& flags) {
  pose_graph::LoadedGraph loaded;
  std::vector<pose_graph::MarginalTopology> topologies;
  try {
    loaded = pose_graph::ReadGraphFile(flags.file);
    for (const auto& t : flags.topologies) topologies.push_back(pose_graph::ParseTopology(t));
  } catch (const common::InputError& e) {
    std::cerr << "ralc bench marginalize: error: " << e.what() << std::endl;
    return common::kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "ralc bench marginalize: error: " << e.what() << std::endl;
    return common::kExitBadInput;
  }
  // The full graph at its optimum: the reference for "before" and the estimate marginalization starts from.
  pose_graph::PoseGraph full = loaded.graph;
  const Timed before = OptimizeFromChordal(full);
  std::printf("%s: %zu nodes, %zu factors\n", flags.file.c_str(), full.num_nodes(), full.num_factors());
  std::printf("  before: optimize %.4f s (%d iterations, chi2 %.6g)\n", before.time_s, before.report.iterations,
              before.report.chi2_final);

  // Regions: square cells of the optimized positions.
  std::map<std::pair<long, long>, std::vector<pose_graph::NodeId>> cells;
  for (const auto& [id, n] : full.nodes()) {
    cells[{static_cast<long>(std::floor(n.pose.x / flags.cell)), static_cast<long>(std::floor(n.pose.y / flags.cell))}]
        .push_back(id);
  }
  for (const auto topology : topologies) {
    pose_graph::PoseGraph g = full;
    pose_graph::MarginalizationOptions options;
    options.topology = topology;
    using Mean = pose_graph::MarginalizationOptions::Mean;
    options.mean = flags.mean == "local"      ? Mean::kLocalOptimum
                   : flags.mean == "estimate" ? Mean::kCurrentEstimate
                                              : Mean::kLinearizedMean;
    double kld_sum = 0, kld_max = 0, marg_time = 0;
    std::size_t removed = 0, marginalizations = 0, max_blanket = 0;
    for (const auto& [cell, ids] : cells) {
      if (flags.max_cells > 0 && static_cast<int>(marginalizations) >= flags.max_cells) break;
      const auto keep = pose_graph::SelectAnchors(g, ids, {}, flags.anchors);
      std::set<pose_graph::NodeId> remove(ids.begin(), ids.end());
      for (const auto id : keep) remove.erase(id);
      if (remove.empty()) continue;
      const auto r = pose_graph::Marginalize(g, remove, options);
      kld_sum += r.kld;
      kld_max = std::max(kld_max, r.kld);
      marg_time += r.time_s;
      removed += r.removed;
      max_blanket = std::max(max_blanket, r.blanket);
      ++marginalizations;
    }
    // Warm (the graph after marginalization, at its estimate) and from a chordal start.
    pose_graph::PoseGraph warm = g;
    const auto t_warm = Clock::now();
    const auto warm_report = pose_graph::Optimize(warm);
    const double warm_s = Seconds(t_warm);
    const Timed after = OptimizeFromChordal(g);
    // How far the kept nodes end from the full optimum.
    double sq = 0;
    for (const auto& [id, n] : g.nodes()) {
      const auto& p = full.node(id).pose;
      sq += (n.pose.x - p.x) * (n.pose.x - p.x) + (n.pose.y - p.y) * (n.pose.y - p.y);
    }
    const double rms = std::sqrt(sq / std::max<std::size_t>(1, g.num_nodes()));
    const double fraction = static_cast<double>(removed) / static_cast<double>(full.num_nodes());
    std::printf("  %s: %zu cells of %.1f m, %zu nodes marginalized (%.1f%%) in %.3f s, largest blanket %zu\n",
                pose_graph::ToString(topology), marginalizations, flags.cell, removed, 100 * fraction, marg_time,
                max_blanket);
    std::printf("    KLD per marginalization: mean %.4g, max %.4g\n",
                marginalizations ? kld_sum / marginalizations : 0.0, kld_max);
    std::printf(
        "    after: %zu nodes, %zu factors; optimize %.4f s from chordal (%d iterations), %.4f s warm (%d); "
        "time ratio %.3f\n",
        g.num_nodes(), g.num_factors(), after.time_s, after.report.iterations, warm_s, warm_report.iterations,
        after.time_s / before.time_s);
    std::printf("    kept nodes vs the full optimum: RMS %.4f m\n", rms);
    if (flags.json) {
      const nlohmann::json j{{"file", flags.file},
                             {"topology", pose_graph::ToString(topology)},
                             {"cell_m", flags.cell},
                             {"anchors_per_cell", flags.anchors},
                             {"mean", flags.mean},
                             {"nodes_before", full.num_nodes()},
                             {"nodes_after", g.num_nodes()},
                             {"marginalized_fraction", fraction},
                             {"marginalizations", marginalizations},
                             {"marginalization_time_s", marg_time},
                             {"kld_mean", marginalizations ? kld_sum / marginalizations : 0.0},
                             {"kld_max", kld_max},
                             {"optimize_before_s", before.time_s},
                             {"optimize_after_s", after.time_s},
                             {"optimize_after_warm_s", warm_s},
                             {"ratio", after.time_s / before.time_s},
                             {"rms_vs_full_m", rms}};
      std::printf("%s\n", j.dump().c_str());
    }
  }
  return common::kExitOk;
}

}  // namespace

void AddBenchMarginalizeCommand(CLI::App& bench, int& exit_code) {
  auto flags = std::make_shared<BenchMargFlags>();
  auto* cmd = bench.add_subcommand(
      "marginalize", "Optimize time before and after marginalizing a pose graph cell by cell, with the KLD");
  cmd->add_option("file", flags->file, "g2o or TORO file")->required();
  cmd->add_option("--cell", flags->cell, "Cell size in metres (one region per cell)")
      ->check(CLI::Range(0.1, 1e6))
      ->capture_default_str();
  cmd->add_option("--max-cells", flags->max_cells, "Marginalize only the first N cells (0: all), the rest stays")
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--anchors", flags->anchors, "Anchors kept per cell")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  cmd->add_option("--topology", flags->topologies, "tree and/or dense")
      ->check(CLI::IsMember({"tree", "dense"}))
      ->capture_default_str();
  cmd->add_option("--mean", flags->mean,
                  "Where the recovered measurements come from: the linearized marginal's mean, the current "
                  "estimate, or the Markov blanket's local optimum")
      ->check(CLI::IsMember({"linearized", "estimate", "local"}))
      ->capture_default_str();
  cmd->add_flag("--json", flags->json, "One JSON line per topology");
  cmd->callback([flags, &exit_code] { exit_code = RunBenchMarginalize(*flags); });
}

}  // namespace ralc::cli
