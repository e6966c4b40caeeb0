// `ralc eval RUN_DIR`: the metrics of a SLAM or exploration run from the files it left
// (components/evaluation/core/run.h, docs/evaluation.md), printed and written as metrics.json.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "components/cli/commands.h"
#include "components/common/core/errors.h"
#include "components/evaluation/core/run.h"

namespace ralc::cli {

namespace {

struct EvalFlags {
  std::string run_dir;
  std::string reference_dir;
  std::string plan;
  std::string out;  // default RUN_DIR/metrics.json; "-" for none
  double max_closure_error_m = 0.25;
  double max_closure_error_rad = 0.1;
};

int RunEval(const EvalFlags& flags) {
  try {
    evaluation::EvaluateOptions options;
    options.reference_dir = flags.reference_dir;
    options.plan = flags.plan;
    options.plans_dir = sim::DefaultPlansDir();
    options.closure_bounds.max_error_m = flags.max_closure_error_m;
    options.closure_bounds.max_error_rad = flags.max_closure_error_rad;
    const evaluation::Metrics m = evaluation::EvaluateRun(flags.run_dir, options);
    if (m.empty()) {
      std::cerr << "ralc eval: error: " << flags.run_dir
                << ": no run files (ground_truth.csv, keyframes.csv, pose_graph.json, map.yaml, ...)" << std::endl;
      return common::kExitBadInput;
    }
    for (const auto& [key, value] : m) std::printf("%-24s %.6g\n", key.c_str(), value);
    const std::string out = flags.out.empty() ? flags.run_dir + "/metrics.json" : flags.out;
    if (out != "-") {
      std::ofstream f(out);
      f << evaluation::MetricsJson(m);
      if (!f) {
        std::cerr << "ralc eval: cannot write " << out << std::endl;
        return common::kExitFailure;
      }
      std::printf("-> %s\n", out.c_str());
    }
    return common::kExitOk;
  } catch (const common::InputError& e) {
    std::cerr << "ralc eval: error: " << e.what() << std::endl;
    return common::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "ralc eval: " << e.what() << std::endl;
    return common::kExitFailure;
  }
}

}  // namespace

void AddEvalCommand(CLI::App& parent, int& exit_code) {
  auto flags = std::make_shared<EvalFlags>();
  auto* eval = parent.add_subcommand(
      "eval",
      "Score a run directory: ATE/RPE, loop closures (false ones against ground truth), submaps, coverage, "
      "mIoU/mDTE against a reference run");
  eval->add_option("run_dir", flags->run_dir, "The run's directory (files listed in docs/evaluation.md)")
      ->required()
      ->check(CLI::ExistingDirectory);
  eval->add_option("--reference", flags->reference_dir,
                   "A run of the same stack localized with ground truth (vio ground_truth=true): mIoU, mDTE")
      ->check(CLI::ExistingDirectory);
  eval->add_option("--plan", flags->plan, "The run's plan (built-in name or file): coverage, map on walls");
  eval->add_option("-o,--out", flags->out, "Where metrics.json goes (default RUN_DIR/metrics.json; - for none)");
  eval->add_option("--max-closure-error-m", flags->max_closure_error_m,
                   "A closure off the ground truth by more than this is false")
      ->capture_default_str();
  eval->add_option("--max-closure-error-rad", flags->max_closure_error_rad, "And by more than this in rotation")
      ->capture_default_str();
  eval->callback([flags, &exit_code] { exit_code = RunEval(*flags); });
}

}  // namespace ralc::cli
