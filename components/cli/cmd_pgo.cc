// `ralc pgo FILE`: optimize a g2o or TORO pose graph and report iterations, chi2 and time.
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>

#include "components/cli/commands.h"
#include "components/common/core/errors.h"
#include "components/pose_graph/core/initialization.h"
#include "components/pose_graph/core/io.h"
#include "components/pose_graph/core/optimizer.h"

namespace ralc::cli {
namespace {

struct PgoFlags {
  std::string file;
  std::string init = "chordal";
  std::string out;
  bool json = false;
  bool verbose = false;
  int threads = 1;
};

int RunPgo(const PgoFlags& flags) {
  using Clock = std::chrono::steady_clock;
  pose_graph::LoadedGraph loaded;
  try {
    loaded = pose_graph::ReadGraphFile(flags.file);
  } catch (const common::InputError& e) {
    std::cerr << "ralc pgo: error: " << e.what() << std::endl;
    return common::kExitBadInput;
  }
  auto& graph = loaded.graph;
  const double chi2_file = graph.Chi2();
  const auto t0 = Clock::now();
  try {
    if (flags.init == "chordal") {
      pose_graph::ChordalInitialization(graph);
    } else if (!loaded.without_estimate.empty()) {
      pose_graph::SpanningTreeInitialization(graph, loaded.without_estimate);
    }
  } catch (const std::exception& e) {
    std::cerr << "ralc pgo: initialization failed: " << e.what() << std::endl;
    return common::kExitFailure;
  }
  const double init_s = std::chrono::duration<double>(Clock::now() - t0).count();
  pose_graph::OptimizerOptions options;
  options.num_threads = flags.threads;
  options.details = flags.verbose;
  const auto report = pose_graph::Optimize(graph, options);
  const double time_s = init_s + report.time_s;
  std::printf("%s: %zu nodes, %zu factors (%s)\n", flags.file.c_str(), graph.num_nodes(), graph.num_factors(),
              loaded.format == pose_graph::GraphFormat::kG2o ? "g2o" : "TORO");
  std::printf("init %s: chi2 %.6g (file estimate %.6g) in %.3f s\n", flags.init.c_str(), report.chi2_initial, chi2_file,
              init_s);
  std::printf("optimized: chi2 %.6g after %d iterations in %.3f s (%s)\n", report.chi2_final, report.iterations,
              report.time_s, report.message.c_str());
  if (flags.verbose) std::printf("%s\n", report.details.c_str());
  std::printf("total time (initialization + optimization) %.3f s\n", time_s);
  if (!flags.out.empty()) {
    try {
      const bool toro = flags.out.size() >= 6 && flags.out.substr(flags.out.size() - 6) == ".graph";
      pose_graph::WriteGraphFile(graph, flags.out,
                                 toro ? pose_graph::GraphFormat::kToro : pose_graph::GraphFormat::kG2o);
      std::printf("wrote %s\n", flags.out.c_str());
    } catch (const common::InputError& e) {
      std::cerr << "ralc pgo: error: " << e.what() << std::endl;
      return common::kExitBadInput;
    }
  }
  if (flags.json) {
    nlohmann::json j{{"chi2_initial", report.chi2_initial},
                     {"chi2_final", report.chi2_final},
                     {"iterations", report.iterations},
                     {"time_s", time_s}};
    std::printf("%s\n", j.dump().c_str());
  }
  return report.converged || report.iterations > 0 ? common::kExitOk : common::kExitFailure;
}

}  // namespace

void AddPgoCommand(CLI::App& parent, int& exit_code) {
  auto flags = std::make_shared<PgoFlags>();
  auto* cmd = parent.add_subcommand("pgo", "Optimize a 2D pose graph (g2o VERTEX_SE2/EDGE_SE2 or TORO VERTEX2/EDGE2)");
  cmd->add_option("file", flags->file, "Pose graph file")->required();
  cmd->add_option("--init", flags->init, "Initial estimate: chordal, or the file's vertices")
      ->check(CLI::IsMember({"chordal", "file"}))
      ->capture_default_str();
  cmd->add_option("--out", flags->out, "Write the optimized graph (.graph: TORO, else g2o)");
  cmd->add_option("--threads", flags->threads, "Solver threads")->check(CLI::Range(1, 64))->capture_default_str();
  cmd->add_flag("--verbose,-v", flags->verbose, "Print the solver's full report (iterations, time split)");
  cmd->add_flag("--json", flags->json, "End with one JSON line (chi2_initial, chi2_final, iterations, time_s)");
  cmd->callback([flags, &exit_code] { exit_code = RunPgo(*flags); });
}

}  // namespace ralc::cli
