#pragma once

// Supervises the processes of one stack on this host: starts them in order (waiting for each to be ready
// when asked), prefixes their output, restarts them by policy, stops them with SIGTERM then SIGKILL, and
// decides the launch's exit code. Heartbeats come through an interface so that the supervision logic does
// not depend on DDS.

#include <atomic>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "components/common/core/clock.h"
#include "components/common/core/status.h"
#include "components/launch/core/output_queue.h"
#include "components/launch/core/process.h"
#include "components/launch/core/shm_janitor.h"
#include "components/launch/core/stack.h"

namespace ralc::launch {

// The latest heartbeat of a process, as the launcher saw it.
struct Heartbeat {
  common::ComponentState state = common::ComponentState::kStarting;
  common::Severity severity = common::Severity::kOk;
  std::string message;
  common::TimeNs received_ns = 0;  // monotonic time of arrival
};

class HeartbeatSource {
 public:
  virtual ~HeartbeatSource() = default;
  // The latest heartbeat from the process `name` with `pid`, if one arrived.
  virtual std::optional<Heartbeat> Latest(const std::string& name, int pid) const = 0;
  // The latest heartbeat from any process named `name` (a process of another host, whose pid it cannot know).
  virtual std::optional<Heartbeat> LatestNamed(const std::string& name) const = 0;
};

struct LaunchOptions {
  int domain = 0;
  std::string host;              // the stack's host this launch runs ("" single-host, "all")
  std::string profile;           // resolved XML profile passed to every component
  std::string security_dir;      // DDS Security directory for every process ($RALC_SECURITY_DIR; "": off)
  std::string bin_dir;           // where ralc_<component> executables are
  double max_runtime_s = 0;      // 0: no limit
  bool validate_configs = true;  // run every component with --check-config before starting anything
  double remote_silent_s = 5.0;  // a shutdown_on_exit remote unheard this long is logged (and when heard again)
  // Output waiting for a slow reader; beyond it lines are dropped and counted (output_queue.h).
  std::size_t output_queue_bytes = 1u << 20;
};

// Per-process outcome, for the summary and --report.
struct ProcessReport {
  std::string name;
  int starts = 0;
  int restarts = 0;
  std::vector<int> pids;
  std::string last_exit;  // e.g. "exit code 0", "" if never ended
  std::string outcome;    // "succeeded", "failed", "stopped", "not started"
};

struct LaunchReport {
  std::string stack;
  std::string host;
  int exit_code = 0;
  std::string reason;
  std::vector<ProcessReport> processes;
};

class Launcher {
 public:
  // `out` receives the launcher's own lines and the children's prefixed output, from a thread of its own
  // (a reader that stops reading never stops the supervision; see output_queue.h).
  Launcher(StackSpec stack, LaunchOptions options, const HeartbeatSource& heartbeats, std::FILE* out = stdout);
  ~Launcher();

  // The command line a process is started with (for components: the resolved executable and the common
  // flags). InputError when a component executable does not exist.
  SpawnSpec CommandFor(const ProcessSpec& spec) const;

  // Checks every component's configuration with --check-config. InputError with the component's own
  // one-line message when one is bad. Starts nothing that stays running.
  void ValidateConfigs() const;

  // Runs until every process ended, a shutdown_on_exit process ended, a required process failed for good,
  // `stop` became true, or max_runtime passed. Returns the exit code (0 or 1).
  //
  // `before_stop`, if given, is called once when the shutdown begins, before any process is signalled; the
  // launcher consults no heartbeat after it. The CLI leaves DDS there: a Fast DDS 2.9 participant that sees
  // a peer leave can abort (an assertion in PDP::check_remote_participant_liveliness when the lease timer
  // fires during the peer's removal), and at a shutdown every peer leaves at once (docs/faults.md).
  int Run(const std::atomic<bool>& stop, const std::function<void()>& before_stop = nullptr);

  const LaunchReport& report() const { return report_; }

  // After Run() and after the caller deleted its own DDS participant (which maps ports the killed children
  // shared): releases the ports of killed children it held and removes the shared-memory files they could
  // not delete.
  void FinalCleanup();

 private:
  enum class State { kPending, kStarting, kRunning, kBackoff, kStopping, kEnded };
  struct Proc {
    ProcessSpec spec;
    State state = State::kPending;
    std::unique_ptr<ChildProcess> child;
    LineBuffer out_lines;
    LineBuffer err_lines;
    common::TimeNs started_ns = 0;
    common::TimeNs restart_at_ns = 0;
    common::TimeNs kill_at_ns = 0;  // SIGKILL deadline while stopping
    bool killed_for_health = false;
    bool failed_for_good = false;
    // The lock files of the child's shared-memory ports, read once it is ready (see PortReservations).
    std::vector<std::string> port_locks;
    common::TimeNs port_scan_ns = 0;
    ProcessReport report;
  };

  void Log(const char* fmt, ...) const;
  void Start(Proc& p, common::TimeNs now);
  void Pump(int timeout_ms);
  void DrainFd(Proc& p, bool err);
  void HandleExit(Proc& p, const ExitStatus& status, common::TimeNs now);
  void CheckHealth(Proc& p, common::TimeNs now);
  void BeginStop(Proc& p, common::TimeNs now, const std::string& why);
  void BeginShutdown(int exit_code, const std::string& reason, common::TimeNs now);
  bool Ready(const Proc& p) const;
  // Another host's shutdown_on_exit process that reported stopping ends this host's launch too.
  void CheckRemotes(common::TimeNs now);
  void CleanShm(double min_age_s) const;

  StackSpec stack_;
  LaunchOptions options_;
  const HeartbeatSource& heartbeats_;
  std::function<void()> before_stop_;    // Run()'s, called by BeginShutdown
  std::unique_ptr<OutputQueue> output_;  // the launcher's lines and its children's, written off this thread
  std::vector<Proc> procs_;
  common::MonotonicClock clock_;
  bool shutting_down_ = false;
  bool killed_children_ = false;
  std::map<std::string, bool> remote_silent_;  // per shutdown_on_exit remote: its heartbeats stopped
  PortReservations reserved_ports_;
  LaunchReport report_;
};

}  // namespace ralc::launch
