#pragma once

// Subcommands of the `ralc` umbrella CLI. Each Add* registers its subcommand on `parent` and, when the
// subcommand runs, stores the process exit code in `exit_code`.

#include <CLI/CLI.hpp>
#include <string>

namespace ralc::cli {

void AddVersionCommand(CLI::App& parent, int& exit_code);
void AddLaunchCommand(CLI::App& parent, int& exit_code);
void AddProfileCommand(CLI::App& parent, int& exit_code);
void AddSimCommand(CLI::App& parent, int& exit_code);
void AddPgoCommand(CLI::App& parent, int& exit_code);
void AddEvalCommand(CLI::App& parent, int& exit_code);
void AddExploreCommand(CLI::App& parent, int& exit_code);
void AddCheckpointCommand(CLI::App& parent, int& exit_code);
void AddTopicCommand(CLI::App& parent, int& exit_code);
void AddNodeCommand(CLI::App& parent, int& exit_code);
// `record` (with `record info`) and `play`.
void AddRecordCommands(CLI::App& parent, int& exit_code);
void AddMapCommand(CLI::App& parent, int& exit_code);
void AddViewCommand(CLI::App& parent, int& exit_code);
void AddDoctorCommand(CLI::App& parent, int& exit_code);
// `ctl` (pause, resume, dock, goto, estop, status) and `teleop`.
void AddCtlCommands(CLI::App& parent, int& exit_code);
// `security init` and `security show` (DDS Security).
void AddSecurityCommand(CLI::App& parent, int& exit_code);

// `bench` is a group: dds, sim, pgo, marginalize, explore, faults, planners.
void AddBenchDdsCommand(CLI::App& bench, int& exit_code);
void AddBenchSimCommand(CLI::App& bench, int& exit_code);
void AddBenchPgoCommand(CLI::App& bench, int& exit_code);
void AddBenchMarginalizeCommand(CLI::App& bench, int& exit_code);
void AddBenchExploreCommand(CLI::App& bench, int& exit_code);
void AddBenchFaultsCommand(CLI::App& bench, int& exit_code);
void AddBenchPlannersCommand(CLI::App& bench, int& exit_code);

}  // namespace ralc::cli
