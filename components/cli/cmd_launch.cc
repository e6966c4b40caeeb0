#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "components/cli/commands.h"
#include "components/common/core/errors.h"
#include "components/common/core/process_info.h"
#include "components/common/core/signals.h"
#include "components/common/dds/participant.h"
#include "components/launch/core/launcher.h"
#include "components/launch/node/dds_heartbeats.h"

namespace ralc::cli {
namespace {

struct LaunchFlags {
  std::string stack;
  std::string host;
  bool list_hosts = false;
  int domain = -1;
  std::string profile;
  double max_runtime_s = 0;
  std::string report;
  bool no_validate = false;
  std::string security_dir;
};

void WriteReport(const std::string& path, const launch::LaunchReport& report) {
  nlohmann::json procs = nlohmann::json::array();
  for (const auto& p : report.processes) {
    procs.push_back({{"name", p.name},
                     {"starts", p.starts},
                     {"restarts", p.restarts},
                     {"pids", p.pids},
                     {"last_exit", p.last_exit},
                     {"outcome", p.outcome}});
  }
  nlohmann::json j{{"stack", report.stack},
                   {"host", report.host},
                   {"exit_code", report.exit_code},
                   {"reason", report.reason},
                   {"processes", procs}};
  std::ofstream out(path);
  out << j.dump(2) << "\n";
}

int RunLaunch(const LaunchFlags& flags) {
  launch::StackSpec stack;
  launch::LaunchOptions options;
  try {
    stack = launch::LoadStack(flags.stack);
    if (flags.list_hosts) {
      if (stack.hosts.empty()) std::cout << "(one host: every process runs where the stack is launched)\n";
      for (const auto& h : stack.hosts) {
        std::cout << h.name << ":";
        for (const auto& p : stack.processes) {
          if (p.host == h.name) std::cout << " " << p.name;
        }
        if (!h.description.empty()) std::cout << "  # " << h.description;
        std::cout << "\n";
      }
      return common::kExitOk;
    }
    stack = launch::SelectHost(stack, flags.host);
    options.host = flags.host;
    options.domain = flags.domain >= 0 ? flags.domain : (stack.domain >= 0 ? stack.domain : dds::DefaultDomainId());
    dds::ValidateDomainId(options.domain);
    options.profile = dds::ResolveProfileFile(!flags.profile.empty() ? flags.profile : stack.profile);
    dds::LoadProfiles(options.profile);
    if (const char* bin = std::getenv("RALC_BIN_DIR"); bin != nullptr && *bin != '\0') {
      options.bin_dir = bin;
    } else {
      options.bin_dir = common::ExecutableDir();
    }
    if (flags.max_runtime_s < 0) throw common::InputError("", "--max-runtime", "must be >= 0");
    options.max_runtime_s = flags.max_runtime_s;
    options.security_dir = dds::ResolveSecurityDir(flags.security_dir);
  } catch (const common::InputError& e) {
    std::cerr << "ralc launch: error: " << e.what() << std::endl;
    return common::kExitBadInput;
  }

  std::atomic<bool> stop{false};
  common::SignalWatcher signals([&](const char*) { stop = true; });
  int rc = 0;
  {
    std::unique_ptr<dds::Participant> participant;
    std::unique_ptr<launch::DdsHeartbeatSource> heartbeats;
    try {
      dds::ParticipantOptions po{"launch_" + stack.name + (options.host.empty() ? "" : "_" + options.host),
                                 options.domain, options.profile};
      po.security_dir = options.security_dir;
      po.identity = "launch";
      participant = std::make_unique<dds::Participant>(po);
      heartbeats = std::make_unique<launch::DdsHeartbeatSource>(*participant);
      launch::Launcher launcher(stack, options, *heartbeats);
      for (const auto& p : stack.processes) launcher.CommandFor(p);  // unknown components fail here
      if (!flags.no_validate) launcher.ValidateConfigs();
      // Leaves DDS before the children do (see Launcher::Run).
      rc = launcher.Run(stop, [&] {
        heartbeats->Close();
        participant.reset();
      });
      if (!flags.report.empty()) WriteReport(flags.report, launcher.report());
      heartbeats.reset();
      participant.reset();
      launcher.FinalCleanup();
    } catch (const common::InputError& e) {
      std::cerr << "ralc launch: error: " << e.what() << std::endl;
      rc = common::kExitBadInput;
    } catch (const std::exception& e) {
      std::cerr << "ralc launch: " << e.what() << std::endl;
      rc = common::kExitFailure;
    }
    heartbeats.reset();
    participant.reset();
  }
  return rc;
}

}  // namespace

void AddLaunchCommand(CLI::App& parent, int& exit_code) {
  auto flags = std::make_shared<LaunchFlags>();
  auto* cmd = parent.add_subcommand("launch", "Start the processes of a stack file on this host and supervise them");
  cmd->add_option("stack", flags->stack, "Stack file (deploy/stacks/NAME.yaml)")->required();
  cmd->add_option("--host", flags->host,
                  "Of a multi-host stack, start this host's processes (all: every process, on this machine)");
  cmd->add_flag("--list-hosts", flags->list_hosts, "Print the stack's hosts and their processes, and exit");
  cmd->add_option("--domain", flags->domain, "DDS domain id (default: the stack's, else $RALC_DOMAIN_ID, else 0)");
  cmd->add_option("--profile", flags->profile, "Fast DDS XML profile (default: the stack's, else localhost-only)");
  cmd->add_option("--max-runtime", flags->max_runtime_s, "Stop everything after this many seconds (0: no limit)");
  cmd->add_option("--security", flags->security_dir,
                  "DDS Security for the whole stack: a directory made by `ralc security init` (default "
                  "$RALC_SECURITY_DIR; docs/security.md)");
  cmd->add_option("--report", flags->report, "Write a JSON summary (starts, restarts, exits) to this file");
  cmd->add_flag("--no-validate", flags->no_validate, "Skip the --check-config pass over every component");
  cmd->callback([flags, &exit_code] { exit_code = RunLaunch(*flags); });
}

}  // namespace ralc::cli
