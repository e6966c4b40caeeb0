#pragma once

// A stack file (deploy/stacks/NAME.yaml): the processes `ralc launch` starts on this host, in order.
//
//   name: demo
//   description: talker and listener exchanging checkable payloads
//   domain: 0                       # optional; --domain and $RALC_DOMAIN_ID override... see docs/cli.md
//   processes:
//     - name: listener
//       component: demo_listener    # build/bin/ralc_demo_listener
//       config: ../config/demo_listener.yaml   # relative to this file
//       args: ["--set", "expect=20"]
//       env: {SOME_VAR: value}
//       ready: heartbeat            # wait for its ACTIVE heartbeat before starting the next process
//       restart: {policy: on-failure, delay_s: 1.0, max_retries: 3}
//       shutdown_on_exit: true      # when it ends, the launch ends with its result
//     - name: tool
//       executable: /usr/bin/env   # any program; gets RALC_DOMAIN_ID and RALC_DDS_PROFILE in its env
//
// A stack may span several hosts (docs/deploy.md): it declares them, every process names its host, and
// `ralc launch STACK --host NAME` starts that host's processes (`--host all`: every process, here).
//
//   hosts:
//     - name: robot
//       profile: ../profiles/unicast_peers.xml   # this host's DDS profile (default: the stack's)
//     - name: laptop
//   processes:
//     - name: sim_bridge
//       host: robot
//       ...

#include <map>
#include <string>
#include <vector>

#include "components/common/core/config.h"

namespace ralc::launch {

struct RestartPolicy {
  std::string policy = "never";  // never | on-failure | on-abnormal (a signal or the health check) | always
  double delay_s = 1.0;
  int max_retries = 3;

  static const common::config::Schema<RestartPolicy>& Schema();
};

struct HostSpec {
  std::string name;
  std::string description;
  std::string profile;  // XML profile for this host's processes, relative to the stack file ("": the stack's)

  static const common::config::Schema<HostSpec>& Schema();
};

struct ProcessSpec {
  std::string name;
  std::string host;        // one of the stack's hosts ("" in a single-host stack)
  std::string component;   // a ralc component: resolved to <bin dir>/ralc_<component>
  std::string executable;  // or any program (a path relative to the stack file, or a name on PATH)
  std::string config;      // component YAML, relative to the stack file
  std::vector<std::string> args;
  std::map<std::string, std::string> env;
  bool required = true;        // failing for good fails the whole launch
  std::string ready = "auto";  // auto | heartbeat | started (auto: heartbeat for components)
  double ready_timeout_s = 20.0;
  double heartbeat_timeout_s = 10.0;  // a ready component silent this long is restarted (0: never)
  double stop_timeout_s = 5.0;        // SIGTERM, then SIGKILL after this long
  bool shutdown_on_exit = false;
  RestartPolicy restart;

  bool is_component() const { return !component.empty(); }
  bool waits_for_heartbeat() const { return ready == "heartbeat" || (ready == "auto" && is_component()); }

  static const common::config::Schema<ProcessSpec>& Schema();
};

struct StackSpec {
  std::string name;
  std::string description;
  int domain = -1;              // -1: from --domain / $RALC_DOMAIN_ID / 0
  std::string profile;          // XML profile, relative to the stack file ("" : the default localhost profile)
  std::vector<HostSpec> hosts;  // empty: every process runs where the stack is launched
  std::vector<ProcessSpec> processes;

  std::vector<ProcessSpec> remote;  // after SelectHost: the processes of the other hosts (not a key)
  std::string file;                 // the file it was read from (not a key)
  std::string base_dir;             // its directory, against which relative paths resolve (not a key)

  static const common::config::Schema<StackSpec>& Schema();
};

// Reads and validates a stack file: unknown keys, wrong types, duplicate or invalid names, a process with
// both or neither of component/executable, a missing config or profile file are InputErrors naming the
// file and the key. Relative paths (config, profile, executables with a '/') are made absolute.
StackSpec LoadStack(const std::string& path);

// The part of a multi-host stack that runs on `host`: its processes, in order, and its profile (the host's
// own, else the stack's). "all" keeps every process (one machine playing every host, with the stack's
// profile). A single-host stack is returned as it is when `host` is "" or "all". InputError when a
// multi-host stack is launched without a host (the message lists them), or for a host it does not declare.
StackSpec SelectHost(const StackSpec& stack, const std::string& host);

}  // namespace ralc::launch
