#include "components/launch/core/launcher.h"

#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdarg>
#include <filesystem>
#include <limits>
#include <utility>

#include "components/common/core/errors.h"
#include "components/launch/core/shm_janitor.h"

namespace ralc::launch {

using common::InputError;
using common::NsToSeconds;
using common::SecondsToNs;
using common::TimeNs;

namespace {
constexpr TimeNs kNever = std::numeric_limits<TimeNs>::max();

std::string Seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f s", s);
  return buf;
}
}  // namespace

Launcher::Launcher(StackSpec stack, LaunchOptions options, const HeartbeatSource& heartbeats, std::FILE* out)
    : stack_(std::move(stack)),
      options_(std::move(options)),
      heartbeats_(heartbeats),
      output_(std::make_unique<OutputQueue>(out, options_.output_queue_bytes)) {
  report_.stack = stack_.name;
  report_.host = options_.host;
  for (const auto& spec : stack_.processes) {
    Proc p;
    p.spec = spec;
    p.report.name = spec.name;
    p.report.outcome = "not started";
    procs_.push_back(std::move(p));
  }
}

Launcher::~Launcher() {
  // Whatever is still alive (only after an exception) is killed with its group.
  for (auto& p : procs_) p.child.reset();
}

void Launcher::Log(const char* fmt, ...) const {
  std::va_list args, again;
  va_start(args, fmt);
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, fmt, args);
  va_end(args);
  std::string line = "[launch] ";
  if (n > 0) {
    const std::size_t prefix = line.size();
    line.resize(prefix + static_cast<std::size_t>(n) + 1);
    std::vsnprintf(&line[prefix], static_cast<std::size_t>(n) + 1, fmt, again);
    line.pop_back();  // the terminating NUL
  }
  va_end(again);
  output_->Push(std::move(line), OutputQueue::Priority::kKeep);
}

SpawnSpec Launcher::CommandFor(const ProcessSpec& spec) const {
  SpawnSpec cmd;
  cmd.env = spec.env;
  cmd.env.emplace("RALC_DOMAIN_ID", std::to_string(options_.domain));
  if (!spec.host.empty()) cmd.env.emplace("RALC_HOST", spec.host);  // heartbeats name the stack's host
  if (!options_.profile.empty()) cmd.env.emplace("RALC_DDS_PROFILE", options_.profile);
  // Every process of the stack, components and programs (e.g. `ralc view`), takes its identity from it.
  if (!options_.security_dir.empty()) cmd.env["RALC_SECURITY_DIR"] = options_.security_dir;
  if (spec.is_component()) {
    cmd.program = options_.bin_dir + "/ralc_" + spec.component;
    if (access(cmd.program.c_str(), X_OK) != 0) {
      std::size_t index = 0;
      while (index < stack_.processes.size() && stack_.processes[index].name != spec.name) ++index;
      throw InputError(stack_.file, "processes[" + std::to_string(index) + "].component",
                       "unknown component '" + spec.component + "' (no executable " + cmd.program + ")");
    }
    cmd.args = {"--name", spec.name, "--domain", std::to_string(options_.domain)};
    if (!options_.profile.empty()) {
      cmd.args.push_back("--profile");
      cmd.args.push_back(options_.profile);
    }
    if (!spec.config.empty()) {
      cmd.args.push_back("--config");
      cmd.args.push_back(spec.config);
    }
  } else {
    cmd.program = spec.executable;
    // A bare name is looked up beside the launcher first (`executable: ralc` runs this build's CLI, e.g.
    // `ralc view`), then on PATH.
    const std::string beside = options_.bin_dir + "/" + spec.executable;
    if (spec.executable.find('/') == std::string::npos && !options_.bin_dir.empty() &&
        access(beside.c_str(), X_OK) == 0) {
      cmd.program = beside;
    }
  }
  cmd.args.insert(cmd.args.end(), spec.args.begin(), spec.args.end());
  return cmd;
}

void Launcher::ValidateConfigs() const {
  for (const auto& spec : stack_.processes) {
    SpawnSpec cmd = CommandFor(spec);
    if (!spec.is_component()) continue;
    cmd.args.push_back("--check-config");
    const RunResult r = RunToCompletion(cmd, 30.0);
    if (r.status.success()) continue;
    // The component printed its own one-line error; pass on its last line.
    std::string line = r.output;
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    if (const auto nl = line.rfind('\n'); nl != std::string::npos) line = line.substr(nl + 1);
    throw InputError(stack_.file, "", "process '" + spec.name + "': " + (line.empty() ? r.status.ToString() : line));
  }
}

void Launcher::CleanShm(double min_age_s) const {
  const auto removed = CleanZombieShm(min_age_s);
  if (!removed.empty()) Log("removed %zu stale shared-memory file(s) left by killed processes", removed.size());
}

void Launcher::FinalCleanup() {
  reserved_ports_.ReleaseAll();
  if (!killed_children_) return;
  // The files of killed children were written until the end: let them age past the janitor's guard.
  usleep(300 * 1000);
  CleanShm(0.2);
}

void Launcher::Start(Proc& p, TimeNs now) {
  SpawnSpec cmd = CommandFor(p.spec);
  // How many times this process was started before: a restarted component rejoins a running stack
  // (docs/faults.md) instead of starting one.
  cmd.env["RALC_RESTARTS"] = std::to_string(p.report.restarts);
  p.started_ns = now;
  try {
    p.child = std::make_unique<ChildProcess>(cmd);
  } catch (const std::exception& e) {
    Log("%s: %s", p.spec.name.c_str(), e.what());
    HandleExit(p, ExitStatus{false, 127}, now);
    return;
  }
  p.killed_for_health = false;
  p.kill_at_ns = kNever;
  ++p.report.starts;
  p.report.pids.push_back(p.child->pid());
  p.report.outcome = "running";
  p.state = p.spec.waits_for_heartbeat() ? State::kStarting : State::kRunning;
  Log("started %s (pid %d)%s", p.spec.name.c_str(), p.child->pid(),
      p.state == State::kStarting ? ", waiting for its heartbeat" : "");
}

void Launcher::CheckRemotes(TimeNs now) {
  for (const auto& r : stack_.remote) {
    if (!r.shutdown_on_exit) continue;
    const auto hb = heartbeats_.LatestNamed(r.name);
    if (!hb) continue;
    // Its heartbeats (1 Hz) stopping and coming back, once each: a link down or a host gone says so here.
    const double age_s = common::NsToSeconds(now - hb->received_ns);
    auto& silent = remote_silent_[r.name];
    if (!silent && age_s > options_.remote_silent_s) {
      silent = true;
      Log("%s on host %s: no heartbeat for %.1f s (the last: %s)", r.name.c_str(), r.host.c_str(), age_s,
          common::ToString(hb->state));
    } else if (silent && age_s < options_.remote_silent_s) {
      silent = false;
      Log("%s on host %s: heard again (%s)", r.name.c_str(), r.host.c_str(), common::ToString(hb->state));
    }
    const bool stopping =
        hb->state == common::ComponentState::kStopping || hb->state == common::ComponentState::kStopped;
    // Stopped by a signal: its own launcher stopped it (to restart it, or because that launch was
    // interrupted); only a process that ended by itself ends the other hosts' launches.
    const bool by_signal = hb->message.rfind("stopping: SIG", 0) == 0;
    if (stopping && !by_signal) {
      BeginShutdown(common::kExitOk, r.name + " on host " + r.host + " ended", now);
      return;
    }
  }
}

bool Launcher::Ready(const Proc& p) const { return p.state == State::kRunning || p.state == State::kEnded; }

void Launcher::BeginStop(Proc& p, TimeNs now, const std::string& why) {
  if (!p.child || p.child->Poll()) return;
  if (p.state == State::kStopping) return;
  if (!why.empty()) Log("stopping %s: %s", p.spec.name.c_str(), why.c_str());
  p.child->Signal(SIGTERM);
  p.state = State::kStopping;
  p.kill_at_ns = now + SecondsToNs(p.spec.stop_timeout_s);
}

void Launcher::BeginShutdown(int exit_code, const std::string& reason, TimeNs now) {
  if (shutting_down_) return;
  shutting_down_ = true;
  report_.exit_code = exit_code;
  report_.reason = reason;
  Log("shutting down: %s", reason.c_str());
  if (auto before_stop = std::exchange(before_stop_, nullptr)) before_stop();
  for (auto it = procs_.rbegin(); it != procs_.rend(); ++it) {
    if (it->state == State::kPending) continue;
    if (it->state == State::kBackoff) {
      it->state = State::kEnded;
      it->report.outcome = "stopped";
      continue;
    }
    BeginStop(*it, now, "");
  }
}

void Launcher::HandleExit(Proc& p, const ExitStatus& status, TimeNs now) {
  if (p.child) {
    DrainFd(p, false);
    DrainFd(p, true);
  }
  p.report.last_exit = status.ToString();
  // A child that died without deleting its participant left its ports behind; held, so that its restart
  // (or any new participant) takes fresh ones while peers still map the old (see PortReservations).
  const auto held =
      shutting_down_ || status.success() ? std::vector<std::string>{} : reserved_ports_.Hold(p.port_locks);
  p.port_locks.clear();
  if (!held.empty()) {
    killed_children_ = true;
    std::string ports;
    for (const auto& f : held) {
      const std::string name = std::filesystem::path(f).filename().string();  // fastrtps_port<N>_el
      ports += (ports.empty() ? "" : ", ") + name.substr(13, name.size() - 16);
    }
    Log("holding shared-memory port(s) %s of %s so that no new participant reuses them", ports.c_str(),
        p.spec.name.c_str());
  }
  if (status.signaled) {
    killed_children_ = true;
    CleanShm(1.0);
  }
  const double ran_s = NsToSeconds(now - p.started_ns);
  p.child.reset();
  if (shutting_down_) {
    Log("%s ended: %s", p.spec.name.c_str(), status.ToString().c_str());
    p.state = State::kEnded;
    p.report.outcome = status.success() ? "succeeded" : "stopped";
    return;
  }
  const bool failed = !status.success() || p.killed_for_health;
  Log("%s %s: %s after %.1f s", p.spec.name.c_str(), failed ? "failed" : "exited", status.ToString().c_str(), ran_s);
  const auto& policy = p.spec.restart.policy;
  // on-abnormal (systemd's): ended by a signal (a crash, a kill) or for its health, not by an exit of its
  // own (a component that ends with an exit code decided to: the explorer's failed exploration).
  const bool abnormal = status.signaled || p.killed_for_health;
  const bool wants_restart =
      policy == "always" || (policy == "on-failure" && failed) || (policy == "on-abnormal" && abnormal);
  if (wants_restart && p.report.restarts < p.spec.restart.max_retries) {
    ++p.report.restarts;
    p.state = State::kBackoff;
    p.restart_at_ns = now + SecondsToNs(p.spec.restart.delay_s);
    Log("restarting %s in %.1f s (restart %d of %d)", p.spec.name.c_str(), p.spec.restart.delay_s, p.report.restarts,
        p.spec.restart.max_retries);
    return;
  }
  if (wants_restart) Log("%s: giving up after %d restarts", p.spec.name.c_str(), p.report.restarts);
  p.state = State::kEnded;
  p.failed_for_good = failed;
  p.report.outcome = failed ? "failed" : "succeeded";
  if (failed && p.spec.required) {
    BeginShutdown(common::kExitFailure, "required process " + p.spec.name + " failed (" + status.ToString() + ")", now);
  } else if (p.spec.shutdown_on_exit) {
    BeginShutdown(failed ? common::kExitFailure : common::kExitOk, p.spec.name + " ended (" + status.ToString() + ")",
                  now);
  } else if (failed) {
    Log("%s failed for good (not required: the launch goes on)", p.spec.name.c_str());
  }
}

void Launcher::CheckHealth(Proc& p, TimeNs now) {
  if (!p.child || (p.state != State::kStarting && p.state != State::kRunning)) return;
  const auto hb = heartbeats_.Latest(p.spec.name, p.child->pid());
  if (p.state == State::kStarting) {
    if (hb && hb->state == common::ComponentState::kActive) {
      p.state = State::kRunning;
      p.port_locks = PortLockFilesOf(p.child->pid());
      p.port_scan_ns = now;
      Log("%s is ready (%.2f s)", p.spec.name.c_str(), NsToSeconds(now - p.started_ns));
    } else if (now - p.started_ns > SecondsToNs(p.spec.ready_timeout_s)) {
      p.killed_for_health = true;
      BeginStop(p, now, "no heartbeat within " + Seconds(p.spec.ready_timeout_s));
    }
    return;
  }
  if (!p.spec.is_component()) return;
  if (p.port_locks.empty() && now - p.port_scan_ns > SecondsToNs(1.0)) {
    p.port_locks = PortLockFilesOf(p.child->pid());
    p.port_scan_ns = now;
  }
  if (hb && hb->severity == common::Severity::kFatal) {
    p.killed_for_health = true;
    BeginStop(p, now, "reported a fatal error: " + hb->message);
    return;
  }
  if (p.spec.heartbeat_timeout_s > 0) {
    const TimeNs last = hb ? std::max(hb->received_ns, p.started_ns) : p.started_ns;
    if (now - last > SecondsToNs(p.spec.heartbeat_timeout_s)) {
      p.killed_for_health = true;
      BeginStop(p, now, "unresponsive (no heartbeat for " + Seconds(p.spec.heartbeat_timeout_s) + ")");
    }
  }
}

void Launcher::DrainFd(Proc& p, bool err) {
  if (!p.child) return;
  const int fd = err ? p.child->stderr_fd() : p.child->stdout_fd();
  if (fd < 0) return;
  LineBuffer& lines = err ? p.err_lines : p.out_lines;
  char buf[8192];
  while (true) {
    const ssize_t n = read(fd, buf, sizeof(buf));
    if (n > 0) {
      for (const auto& line : lines.Feed(buf, static_cast<std::size_t>(n))) {
        output_->Push("[" + p.spec.name + "] " + line);
      }
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) break;
    // EOF or error: the stream is done.
    if (auto rest = lines.Flush()) output_->Push("[" + p.spec.name + "] " + *rest);
    err ? p.child->CloseStderr() : p.child->CloseStdout();
    break;
  }
}

void Launcher::Pump(int timeout_ms) {
  std::vector<pollfd> fds;
  std::vector<std::pair<Proc*, bool>> owners;
  for (auto& p : procs_) {
    if (!p.child) continue;
    if (p.child->stdout_fd() >= 0) {
      fds.push_back({p.child->stdout_fd(), POLLIN, 0});
      owners.emplace_back(&p, false);
    }
    if (p.child->stderr_fd() >= 0) {
      fds.push_back({p.child->stderr_fd(), POLLIN, 0});
      owners.emplace_back(&p, true);
    }
  }
  if (fds.empty()) {
    usleep(static_cast<useconds_t>(timeout_ms) * 1000);
    return;
  }
  if (poll(fds.data(), fds.size(), timeout_ms) <= 0) return;
  for (std::size_t i = 0; i < fds.size(); ++i) {
    if (fds[i].revents != 0) DrainFd(*owners[i].first, owners[i].second);
  }
}

int Launcher::Run(const std::atomic<bool>& stop, const std::function<void()>& before_stop) {
  before_stop_ = before_stop;
  const TimeNs begin = clock_.Now();
  const std::string security = options_.security_dir.empty() ? "" : ", DDS Security " + options_.security_dir;
  if (options_.host.empty()) {
    Log("stack '%s': %zu process(es), domain %d%s", stack_.name.c_str(), procs_.size(), options_.domain,
        security.c_str());
  } else {
    Log("stack '%s', host %s: %zu process(es), domain %d, profile %s%s", stack_.name.c_str(), options_.host.c_str(),
        procs_.size(), options_.domain, options_.profile.c_str(), security.c_str());
  }
  while (true) {
    const TimeNs now = clock_.Now();
    if (!shutting_down_) {
      if (stop.load()) {
        BeginShutdown(common::kExitOk, "interrupted", now);
      } else if (options_.max_runtime_s > 0 && now - begin >= SecondsToNs(options_.max_runtime_s)) {
        BeginShutdown(common::kExitOk, "max runtime reached", now);
      }
    }
    for (auto& p : procs_) {
      if (p.child) {
        if (auto status = p.child->Poll()) HandleExit(p, *status, now);
      }
    }
    for (auto& p : procs_) {
      if (p.state == State::kStopping && now >= p.kill_at_ns && p.child) {
        Log("%s did not stop within %.1f s: SIGKILL", p.spec.name.c_str(), p.spec.stop_timeout_s);
        p.child->Signal(SIGKILL);
        p.kill_at_ns = kNever;
      }
    }
    if (!shutting_down_) CheckRemotes(now);
    if (!shutting_down_) {
      for (auto& p : procs_) CheckHealth(p, now);
      for (auto& p : procs_) {
        if (p.state == State::kBackoff && now >= p.restart_at_ns) Start(p, now);
      }
      for (std::size_t i = 0; i < procs_.size() && !shutting_down_; ++i) {
        if (procs_[i].state == State::kPending) {
          Start(procs_[i], now);
          break;
        }
        if (!Ready(procs_[i])) break;  // later processes wait until this one is ready
      }
      bool all_ended = true;
      for (const auto& p : procs_) all_ended = all_ended && p.state == State::kEnded;
      if (all_ended && !shutting_down_) {
        bool failed = false;
        for (const auto& p : procs_) failed = failed || (p.failed_for_good && p.spec.required);
        report_.exit_code = failed ? common::kExitFailure : common::kExitOk;
        report_.reason = "all processes ended";
        Log("all processes ended");
        break;
      }
    } else {
      bool any_alive = false;
      for (const auto& p : procs_) any_alive = any_alive || p.child != nullptr;
      if (!any_alive) break;
    }
    Pump(20);
  }
  before_stop_ = nullptr;
  report_.processes.clear();
  for (const auto& p : procs_) report_.processes.push_back(p.report);
  for (const auto& p : procs_) {
    Log("summary: %-16s %-12s starts %d, restarts %d%s%s", p.spec.name.c_str(), p.report.outcome.c_str(),
        p.report.starts, p.report.restarts, p.report.last_exit.empty() ? "" : ", last ", p.report.last_exit.c_str());
  }
  Log("exit code %d (%s)", report_.exit_code, report_.reason.c_str());
  output_->Flush(std::chrono::seconds(5));  // bounded: the reader may have stopped reading
  return report_.exit_code;
}

}  // namespace ralc::launch
