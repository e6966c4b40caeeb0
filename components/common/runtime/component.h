#pragma once

// The process skeleton every ralc component shares:
//
//   int main(int argc, char** argv) {
//     return ralc::runtime::RunComponent<TalkerOptions>(argc, argv, {"demo_talker", "Publishes ..."},
//         [](NodeContext& ctx, const TalkerOptions& o) { return std::make_unique<TalkerNode>(ctx, o); });
//   }
//
// Flags common to every component:
//   --config FILE     YAML whose keys mirror the Options struct (missing keys keep their defaults)
//   --set KEY=VALUE   override one key (repeatable; dotted keys reach nested sections)
//   --domain N        DDS domain id (default $RALC_DOMAIN_ID, else 0)
//   --profile FILE    Fast DDS XML profiles (default $RALC_DDS_PROFILE, else deploy/profiles/localhost.xml)
//   --name NAME       participant / heartbeat name (default: the component name)
//   --max-runtime S   stop cleanly after S wall seconds (0: run until SIGINT/SIGTERM)
//   --log-level L     trace|debug|info|warn|error|critical|off
//   --sim-time        follow the simulator's clock (sim/clock) instead of wall time
//   --lockstep        take part in the simulator's lockstep (implies --sim-time; docs/lockstep.md)
//   --check-config    validate the configuration and exit
//   --print-config    print the effective configuration (with documentation) and exit
//
// Bad input (flags, config, profile) prints one line "NAME: error: FILE:LINE: key 'K': problem" to stderr
// and exits with code 2 before anything is started. SIGINT/SIGTERM and --max-runtime stop cleanly
// (exit 0); a node asking to stop chooses the exit code.

#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "components/common/core/errors.h"
#include "components/common/runtime/node_context.h"

namespace ralc::runtime {

struct ComponentInfo {
  std::string name;
  std::string description;
};

struct RunnerFlags {
  std::string config_path;
  std::vector<std::string> overrides;
  std::string profile;
  std::string log_level = "info";
  std::string name;
  std::string security_dir;  // DDS Security (docs/security.md); default $RALC_SECURITY_DIR
  std::string identity;      // the identity of security_dir to take; default the component's type
  int domain = 0;
  double max_runtime_s = 0;
  bool sim_time = false;
  bool lockstep = false;
  bool check_config = false;
  bool print_config = false;
};

class LockstepClient;

// One node and what it runs on: its participant, clock (wall or sim), strand, timers, heartbeat
// (`system/status` every second) and, with --lockstep, its lockstep client. A process hosts one
// (RunComponent) or several (ralc_container, the composed stack).
class NodeHost {
 public:
  // Creates the participant (InputError for a bad domain or profile, std::runtime_error when Fast DDS
  // refuses) and the clock, strand and timers; `request_stop(code, reason)` is what the node's RequestStop
  // calls. The profile must be loaded already.
  NodeHost(const RunnerFlags& flags, const std::string& profile, std::shared_ptr<spdlog::logger> logger,
           std::function<void(int, const std::string&)> request_stop);
  ~NodeHost();
  NodeHost(const NodeHost&) = delete;
  NodeHost& operator=(const NodeHost&) = delete;

  // Builds the node (its constructor's InputError or other exceptions propagate) and starts it.
  void Start(const std::function<std::unique_ptr<Node>(NodeContext&)>& make_node);
  // Stops timers and callbacks, destroys the node, publishes the last heartbeat. Idempotent.
  void Stop(const std::string& reason);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Non-template part of RunComponent.
class ComponentRunner {
 public:
  explicit ComponentRunner(ComponentInfo info);

  // Parses the common flags. Returns -1 to go on, otherwise the exit code (help printed: 0, bad flag: 2).
  // Blocks SIGINT/SIGTERM in the calling thread first, so every thread created later inherits the mask and
  // only the runner's signal thread sees them.
  int ParseFlags(int argc, char** argv);
  const RunnerFlags& flags() const { return flags_; }

  // Prints the one-line bad-input message and returns kExitBadInput.
  int BadInput(const std::string& message) const;

  // Creates the participant, clock, strand, timers and heartbeat, builds the node, and runs until a signal,
  // --max-runtime, or the node's RequestStop. Returns the exit code.
  int Run(const std::function<std::unique_ptr<Node>(NodeContext&)>& make_node);

  // Several nodes in this process (a container), each with its own flags and NodeHost, started in order
  // (the first with this runner's logger), `on_started` called once all are; runs like Run until a signal,
  // this runner's --max-runtime or any node's RequestStop, then stops them in reverse order. A node that
  // fails to start stops the ones started before it.
  struct HostedNode {
    RunnerFlags flags;
    std::function<std::unique_ptr<Node>(NodeContext&)> make_node;
  };
  int RunHosts(const std::vector<HostedNode>& nodes, const std::function<void(spdlog::logger&)>& on_started = {});

 private:
  ComponentInfo info_;
  RunnerFlags flags_;
};

namespace detail {
// Options may declare `static void ValidateInputs(const Options&)`: checks that need files (a floor plan,
// a map) and throw common::InputError. It runs before anything starts, and under --check-config.
template <class O, class = void>
struct HasValidateInputs : std::false_type {};
template <class O>
struct HasValidateInputs<O, std::void_t<decltype(O::ValidateInputs(std::declval<const O&>()))>> : std::true_type {};
}  // namespace detail

template <class Options>
int RunComponent(int argc, char** argv, ComponentInfo info,
                 const std::function<std::unique_ptr<Node>(NodeContext&, const Options&)>& make_node) {
  ComponentRunner runner(std::move(info));
  if (const int rc = runner.ParseFlags(argc, argv); rc >= 0) return rc;
  Options options;
  try {
    options = Options::Schema().LoadFileWithOverrides(runner.flags().config_path, runner.flags().overrides);
    if constexpr (detail::HasValidateInputs<Options>::value) {
      if (!runner.flags().print_config) Options::ValidateInputs(options);
    }
  } catch (const common::InputError& e) {
    return runner.BadInput(e.what());
  }
  if (runner.flags().print_config) {
    std::cout << Options::Schema().Dump(options);
    return common::kExitOk;
  }
  if (runner.flags().check_config) {
    std::cout << (runner.flags().config_path.empty() ? std::string("defaults") : runner.flags().config_path)
              << ": ok\n";
    return common::kExitOk;
  }
  return runner.Run([&](NodeContext& ctx) { return make_node(ctx, options); });
}

}  // namespace ralc::runtime
