// ralc: the umbrella command line, in the spirit of `ros2 <verb>`.
#include <CLI/CLI.hpp>
#include <iostream>

#include "components/cli/commands.h"
#include "components/common/core/errors.h"
#include "components/common/core/logging.h"
#include "components/common/core/signals.h"

int main(int argc, char** argv) {
  // SIGINT/SIGTERM are handled by a watcher thread (common::SignalWatcher); block them before any thread
  // (Fast DDS's included) exists, so that every thread inherits the mask.
  ralc::common::BlockStopSignals();
  // What a command prints on stdout is its result (`ralc doctor --json | jq`); Fast DDS's warnings and any
  // other log line go to stderr.
  ralc::common::SetUpToolLogging("ralc", spdlog::level::info);

  CLI::App app{"ralc: region-based SLAM-aware exploration with active loop closure", "ralc"};
  app.require_subcommand(1);
  int exit_code = 0;
  ralc::cli::AddVersionCommand(app, exit_code);
  ralc::cli::AddLaunchCommand(app, exit_code);
  ralc::cli::AddProfileCommand(app, exit_code);
  ralc::cli::AddSimCommand(app, exit_code);
  ralc::cli::AddPgoCommand(app, exit_code);
  ralc::cli::AddEvalCommand(app, exit_code);
  ralc::cli::AddExploreCommand(app, exit_code);
  ralc::cli::AddCheckpointCommand(app, exit_code);
  ralc::cli::AddTopicCommand(app, exit_code);
  ralc::cli::AddNodeCommand(app, exit_code);
  ralc::cli::AddRecordCommands(app, exit_code);
  ralc::cli::AddMapCommand(app, exit_code);
  ralc::cli::AddViewCommand(app, exit_code);
  ralc::cli::AddDoctorCommand(app, exit_code);
  ralc::cli::AddCtlCommands(app, exit_code);
  ralc::cli::AddSecurityCommand(app, exit_code);
  CLI::App* bench = app.add_subcommand(
      "bench", "Benchmarks that print their figures (dds, sim, pgo, marginalize, explore, faults, planners)");
  bench->require_subcommand(1);
  ralc::cli::AddBenchDdsCommand(*bench, exit_code);
  ralc::cli::AddBenchSimCommand(*bench, exit_code);
  ralc::cli::AddBenchPgoCommand(*bench, exit_code);
  ralc::cli::AddBenchMarginalizeCommand(*bench, exit_code);
  ralc::cli::AddBenchExploreCommand(*bench, exit_code);
  ralc::cli::AddBenchFaultsCommand(*bench, exit_code);
  ralc::cli::AddBenchPlannersCommand(*bench, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "ralc: error: " << e.what() << "\n";
    return ralc::common::kExitBadInput;
  }
  return exit_code;
}
