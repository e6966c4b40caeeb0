// ralc: the umbrella command line, in the spirit of `ros2 <verb>`.
#include <signal.h>

#include <CLI/CLI.hpp>
#include <iostream>

#include "components/cli/commands.h"
#include "components/common/core/errors.h"

int main(int argc, char** argv) {
  // SIGINT/SIGTERM are handled by a watcher thread (see WatchStopSignals); block them before any thread
  // (Fast DDS's included) exists, so that every thread inherits the mask.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  CLI::App app{"ralc: region-based SLAM-aware exploration with active loop closure", "ralc"};
  app.require_subcommand(1);
  int exit_code = 0;
  ralc::cli::AddVersionCommand(app, exit_code);
  ralc::cli::AddLaunchCommand(app, exit_code);
  ralc::cli::AddProfileCommand(app, exit_code);
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks that print their figures (dds; later pgo, sim, explore)");
  bench->require_subcommand(1);
  ralc::cli::AddBenchDdsCommand(*bench, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::cerr << "ralc: error: " << e.what() << "\n";
    return ralc::common::kExitBadInput;
  }
  return exit_code;
}
