// `ralc bench pgo FILE...`: this solver vs a plain Ceres formulation (autodiff, default LM options,
// SPARSE_NORMAL_CHOLESKY), both from the same chordal initialization, per file in the same run.
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "components/cli/commands.h"
#include "components/common/core/errors.h"
#include "components/pose_graph/core/initialization.h"
#include "components/pose_graph/core/io.h"
#include "components/pose_graph/core/optimizer.h"
#include "components/pose_graph/core/plain_solver.h"

namespace ralc::cli {
namespace {

struct BenchPgoFlags {
  std::vector<std::string> files;
  bool json = false;
  int repeats = 3;
};

nlohmann::json Entry(double time_s, const pose_graph::OptimizationReport& r) {
  return {{"time_s", time_s}, {"chi2", r.chi2_final}, {"iterations", r.iterations}};
}

int RunBenchPgo(const BenchPgoFlags& flags) {
  using Clock = std::chrono::steady_clock;
  for (const auto& file : flags.files) {
    pose_graph::LoadedGraph loaded;
    try {
      loaded = pose_graph::ReadGraphFile(file);
    } catch (const common::InputError& e) {
      std::cerr << "ralc bench pgo: error: " << e.what() << std::endl;
      return common::kExitBadInput;
    }
    // Best of `repeats` for each, alternating, each from a fresh copy of the same initialization.
    double best_ours = 1e30, best_plain = 1e30;
    pose_graph::OptimizationReport ours, plain;
    for (int k = 0; k < flags.repeats; ++k) {
      for (int which = 0; which < 2; ++which) {
        pose_graph::PoseGraph g = loaded.graph;
        const auto t0 = Clock::now();
        pose_graph::ChordalInitialization(g);
        const auto r = which == 0 ? pose_graph::Optimize(g) : pose_graph::OptimizePlain(g);
        const double t = std::chrono::duration<double>(Clock::now() - t0).count();
        if (which == 0 && t < best_ours) best_ours = t, ours = r;
        if (which == 1 && t < best_plain) best_plain = t, plain = r;
      }
    }
    const double ratio = best_ours / best_plain;
    const double chi2_diff = std::abs(ours.chi2_final - plain.chi2_final) / std::max(plain.chi2_final, 1e-12);
    std::printf("%s: %zu nodes, %zu edges\n", file.c_str(), loaded.graph.num_nodes(), loaded.graph.num_factors());
    std::printf("  ours : %.4f s, chi2 %.6g, %d iterations\n", best_ours, ours.chi2_final, ours.iterations);
    std::printf("  plain: %.4f s, chi2 %.6g, %d iterations\n", best_plain, plain.chi2_final, plain.iterations);
    std::printf("  ratio %.3f (target <= 0.5), chi2 difference %.4f%% (target <= 0.1%%)\n", ratio, 100 * chi2_diff);
    if (flags.json) {
      nlohmann::json j{
          {"file", file}, {"ours", Entry(best_ours, ours)}, {"plain", Entry(best_plain, plain)}, {"ratio", ratio}};
      std::printf("%s\n", j.dump().c_str());
    }
  }
  return common::kExitOk;
}

}  // namespace

void AddBenchPgoCommand(CLI::App& bench, int& exit_code) {
  auto flags = std::make_shared<BenchPgoFlags>();
  auto* cmd = bench.add_subcommand("pgo", "Pose graph optimization: this solver vs a plain Ceres formulation");
  cmd->add_option("files", flags->files, "g2o or TORO files")->required();
  cmd->add_option("--repeats", flags->repeats, "Runs per solver (the best counts)")->check(CLI::Range(1, 100));
  cmd->add_flag("--json", flags->json, "One JSON line per file");
  cmd->callback([flags, &exit_code] { exit_code = RunBenchPgo(*flags); });
}

}  // namespace ralc::cli
