// The supervision logic with real child processes (shell one-liners) and scripted heartbeats: no DDS.
#include "components/launch/core/launcher.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <thread>

#include "tests/support/harness.h"

namespace ralc::launch {
namespace {

// Heartbeats a test controls: a process is "active" from the moment the test marks its name.
class FakeHeartbeats : public HeartbeatSource {
 public:
  std::optional<Heartbeat> Latest(const std::string& name, int) const override {
    std::lock_guard<std::mutex> l(mutex_);
    auto it = active_.find(name);
    if (it == active_.end()) return std::nullopt;
    Heartbeat hb;
    hb.state = common::ComponentState::kActive;
    hb.received_ns = clock_.Now();
    return hb;
  }
  std::optional<Heartbeat> LatestNamed(const std::string& name) const override {
    std::lock_guard<std::mutex> l(mutex_);
    auto it = remote_.find(name);
    if (it == remote_.end()) return std::nullopt;
    Heartbeat hb;
    hb.state = it->second.first;
    hb.message = it->second.second;
    const auto frozen = frozen_.find(name);
    hb.received_ns = frozen != frozen_.end() ? frozen->second : clock_.Now();
    return hb;
  }
  void SetActive(const std::string& name) {
    std::lock_guard<std::mutex> l(mutex_);
    active_[name] = true;
  }
  // A process of another host (known by name only) reports `state`.
  void SetRemote(const std::string& name, common::ComponentState state, const std::string& message = "") {
    std::lock_guard<std::mutex> l(mutex_);
    remote_[name] = {state, message};
    frozen_.erase(name);
  }
  // Its heartbeats stop arriving (until the next SetRemote).
  void SilenceRemote(const std::string& name) {
    std::lock_guard<std::mutex> l(mutex_);
    frozen_[name] = clock_.Now();
  }

 private:
  common::MonotonicClock clock_;
  mutable std::mutex mutex_;
  std::map<std::string, bool> active_;
  std::map<std::string, std::pair<common::ComponentState, std::string>> remote_;
  std::map<std::string, common::TimeNs> frozen_;
};

ProcessSpec Shell(const std::string& name, const std::string& script) {
  ProcessSpec p;
  p.name = name;
  p.executable = "sh";
  p.args = {"-c", script};
  return p;
}

// A process that counts its starts in the file `counter` (which survives restarts) as $n, then runs
// `script`, restarted by `policy` quickly, up to 5 times.
ProcessSpec CountingStarts(const std::string& name, const std::string& counter, const std::string& script,
                           const std::string& policy) {
  auto p =
      Shell(name, "n=$(cat " + counter + " 2>/dev/null || echo 0); n=$((n+1)); echo $n > " + counter + "; " + script);
  p.restart.policy = policy;
  p.restart.delay_s = 0.05;
  p.restart.max_retries = 5;
  return p;
}

struct Outcome {
  int exit_code;
  std::string output;
  LaunchReport report;
};

Outcome RunStack(std::vector<ProcessSpec> procs, const HeartbeatSource& hb, double max_runtime_s = 20.0,
                 std::vector<ProcessSpec> remote = {}, double remote_silent_s = 5.0,
                 const std::function<void()>& before_stop = nullptr) {
  StackSpec stack;
  stack.name = "test";
  stack.processes = std::move(procs);
  stack.remote = std::move(remote);
  LaunchOptions options;
  options.max_runtime_s = max_runtime_s;
  options.remote_silent_s = remote_silent_s;
  std::FILE* out = std::tmpfile();
  Launcher launcher(stack, options, hb, out);
  std::atomic<bool> stop{false};
  const int rc = launcher.Run(stop, before_stop);
  std::rewind(out);
  std::string text;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof(buf), out)) > 0;) text.append(buf, n);
  std::fclose(out);
  return {rc, text, launcher.report()};
}

TEST(Launcher, PrefixesOutputAndEndsWhenEverythingEnded) {
  FakeHeartbeats hb;
  const auto o = RunStack({Shell("first", "echo hello; echo oops >&2"), Shell("second", "echo world")}, hb);
  EXPECT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("[first] hello"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("[first] oops"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("[second] world"), std::string::npos) << o.output;
  EXPECT_EQ(o.report.processes[0].outcome, "succeeded");
}

// Nobody reads the launch's output (a paused pager, a stuck ssh session, a test waiting elsewhere): the
// pipe fills, and the supervision goes on all the same; what did not fit is counted once it is read again.
TEST(Launcher, AnOutputNobodyReadsDoesNotStopTheSupervision) {
  FakeHeartbeats hb;
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  std::FILE* out = fdopen(fds[1], "w");
  ASSERT_NE(out, nullptr);
  StackSpec stack;
  stack.name = "test";
  // 2 MB of output against a 64 KB pipe, beside a process that must still be supervised to its end.
  auto chatty = Shell("chatty",
                      "i=0; while [ $i -lt 20000 ]; do echo \"line $i of a hundred bytes or so, padded "
                      "with some words to make it long enough\"; i=$((i+1)); done");
  stack.processes = {chatty, Shell("after", "sleep 1; echo started after")};
  LaunchOptions options;
  options.max_runtime_s = 60;
  std::string got;
  int rc = -1;
  std::thread reader;
  {
    Launcher launcher(stack, options, hb, out);
    std::atomic<bool> stop{false};
    rc = launcher.Run(stop);  // before the queue, this blocked for good once the pipe was full
    reader = std::thread([&] {
      char buf[65536];
      for (ssize_t n; (n = read(fds[0], buf, sizeof(buf))) > 0;) got.append(buf, static_cast<std::size_t>(n));
    });
  }
  std::fclose(out);
  reader.join();
  close(fds[0]);
  EXPECT_EQ(rc, 0);
  EXPECT_NE(got.find("[chatty] line 0 of"), std::string::npos) << got.substr(0, 200);
  EXPECT_NE(got.find("lines of output dropped: the output was not read fast enough"), std::string::npos);
  EXPECT_NE(got.find("[launch] exit code 0"), std::string::npos);
}

TEST(Launcher, RestartsAFailingProcessAndCountsRestarts) {
  FakeHeartbeats hb;
  ralc::testing::TempDir dir;
  // Fails twice, then succeeds: the counter file survives restarts.
  const std::string counter = dir.path() + "/n";
  const auto p =
      CountingStarts("flaky", counter, "echo \"restarts before: $RALC_RESTARTS\"; [ $n -ge 3 ]", "on-failure");
  const auto o = RunStack({p}, hb);
  EXPECT_EQ(o.exit_code, 0) << o.output;
  EXPECT_EQ(o.report.processes[0].starts, 3);
  EXPECT_EQ(o.report.processes[0].restarts, 2);
  EXPECT_NE(o.output.find("(restart 2 of 5)"), std::string::npos) << o.output;
  // Each start is told how many came before it (a restarted component joins the running stack).
  for (const char* line : {"[flaky] restarts before: 0", "[flaky] restarts before: 1", "[flaky] restarts before: 2"}) {
    EXPECT_NE(o.output.find(line), std::string::npos) << line << "\n" << o.output;
  }
}

TEST(Launcher, OnAbnormalRestartsAfterASignalButNotAfterAnExitOfItsOwn) {
  FakeHeartbeats hb;
  ralc::testing::TempDir dir;
  // Killed by a signal the first time (a crash), then ends with exit code 1 (its own decision): one restart.
  const std::string counter = dir.path() + "/n";
  const auto p = CountingStarts("crashy", counter, "if [ $n -eq 1 ]; then kill -9 $$; fi; exit 1", "on-abnormal");
  const auto o = RunStack({p}, hb);
  EXPECT_EQ(o.report.processes[0].starts, 2) << o.output;
  EXPECT_EQ(o.report.processes[0].restarts, 1) << o.output;
  EXPECT_EQ(o.report.processes[0].outcome, "failed");
}

TEST(Launcher, RequiredProcessFailingForGoodFailsTheLaunchAndStopsTheOthers) {
  FakeHeartbeats hb;
  auto bad = Shell("bad", "exit 4");
  bad.restart.policy = "on-failure";
  bad.restart.delay_s = 0.01;
  bad.restart.max_retries = 1;
  const auto o = RunStack({Shell("long", "sleep 30"), bad}, hb);
  EXPECT_EQ(o.exit_code, 1) << o.output;
  EXPECT_EQ(o.report.processes[1].starts, 2);
  EXPECT_EQ(o.report.processes[1].outcome, "failed");
  EXPECT_EQ(o.report.processes[0].outcome, "stopped");
  EXPECT_NE(o.output.find("giving up after 1 restarts"), std::string::npos) << o.output;
}

TEST(Launcher, OptionalProcessFailureDoesNotFailTheLaunch) {
  FakeHeartbeats hb;
  auto opt = Shell("optional", "exit 1");
  opt.required = false;
  const auto o = RunStack({opt, Shell("main", "true")}, hb);
  EXPECT_EQ(o.exit_code, 0) << o.output;
  EXPECT_EQ(o.report.processes[0].outcome, "failed");
}

TEST(Launcher, WaitsForReadinessBeforeStartingTheNext) {
  FakeHeartbeats hb;
  ralc::testing::TempDir dir;
  auto first = Shell("first", "sleep 30");
  first.ready = "heartbeat";
  auto second = Shell("second", "echo second-started");
  second.shutdown_on_exit = true;
  std::thread marker([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    hb.SetActive("first");
  });
  const auto t0 = std::chrono::steady_clock::now();
  const auto o = RunStack({first, second}, hb);
  marker.join();
  EXPECT_GE(std::chrono::steady_clock::now() - t0, std::chrono::milliseconds(300));
  EXPECT_EQ(o.exit_code, 0) << o.output;
  const auto ready = o.output.find("first is ready");
  const auto started = o.output.find("second-started");
  ASSERT_NE(ready, std::string::npos) << o.output;
  ASSERT_NE(started, std::string::npos) << o.output;
  EXPECT_LT(ready, started);
}

TEST(Launcher, NoHeartbeatWithinTheTimeoutIsAFailure) {
  FakeHeartbeats hb;
  auto silent = Shell("silent", "sleep 30");
  silent.ready = "heartbeat";
  silent.ready_timeout_s = 0.3;
  const auto o = RunStack({silent, Shell("never", "echo never-started")}, hb);
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_EQ(o.output.find("never-started"), std::string::npos) << o.output;
  EXPECT_EQ(o.report.processes[1].outcome, "not started");
  EXPECT_NE(o.output.find("no heartbeat within"), std::string::npos) << o.output;
}

TEST(Launcher, EscalatesToSigkillWhenSigtermIsIgnored) {
  FakeHeartbeats hb;
  auto stubborn = Shell("stubborn", "trap '' TERM; echo armed; while true; do sleep 0.05; done");
  stubborn.stop_timeout_s = 0.3;
  const auto t0 = std::chrono::steady_clock::now();
  const auto o = RunStack({stubborn}, hb, /*max_runtime_s=*/0.5);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  EXPECT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("did not stop within 0.3 s: SIGKILL"), std::string::npos) << o.output;
  EXPECT_NE(o.report.processes[0].last_exit.find("signal 9"), std::string::npos) << o.report.processes[0].last_exit;
}

TEST(Launcher, ShutdownOnExitEndsTheLaunchWithThatResult) {
  FakeHeartbeats hb;
  auto main = Shell("main", "exit 2");
  main.shutdown_on_exit = true;
  main.required = false;
  const auto o = RunStack({Shell("server", "sleep 30"), main}, hb);
  EXPECT_EQ(o.exit_code, 1) << o.output;
  EXPECT_NE(o.output.find("shutting down: main ended (exit code 2)"), std::string::npos) << o.output;
}

// The CLI leaves DDS in before_stop, while its children still run: it is called once, before any of them
// is signalled, and not at all when every process ended by itself.
TEST(Launcher, BeforeStopRunsOnceBeforeAnyProcessIsSignalled) {
  FakeHeartbeats hb;
  ralc::testing::TempDir dir;
  const std::string term = dir.path() + "/term";
  auto server = Shell("server", "trap 'echo x > " + term + "; exit 0' TERM; while :; do sleep 0.05; done");
  auto main = Shell("main", "sleep 0.5");
  main.shutdown_on_exit = true;
  int calls = 0;
  bool signalled_before = true;
  const auto o = RunStack({server, main}, hb, 20.0, {}, 5.0, [&] {
    ++calls;
    // Had the launcher sent SIGTERM already, the server's trap would have written the file by now.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    signalled_before = std::filesystem::exists(term);
  });
  EXPECT_EQ(o.exit_code, 0) << o.output;
  EXPECT_EQ(calls, 1) << o.output;
  EXPECT_FALSE(signalled_before) << o.output;
  EXPECT_TRUE(std::filesystem::exists(term)) << "the server was not stopped by SIGTERM\n" << o.output;

  int calls_all_ended = 0;
  const auto ended = RunStack({Shell("only", "true")}, hb, 20.0, {}, 5.0, [&] { ++calls_all_ended; });
  EXPECT_EQ(ended.exit_code, 0) << ended.output;
  EXPECT_EQ(calls_all_ended, 0) << ended.output;
}

// A robot + laptop stack: the explorer (shutdown_on_exit) runs on the laptop; the robot's launch ends when
// the explorer's heartbeat says it is stopping, and not while it is active.
TEST(Launcher, AnotherHostsShutdownOnExitProcessEndsThisHostsLaunch) {
  FakeHeartbeats hb;
  ProcessSpec explorer;
  explorer.name = "explorer";
  explorer.component = "explorer";
  explorer.host = "laptop";
  explorer.shutdown_on_exit = true;
  ProcessSpec mapper = explorer;
  mapper.name = "mapper";
  mapper.shutdown_on_exit = false;
  hb.SetRemote("explorer", common::ComponentState::kActive);
  hb.SetRemote("mapper", common::ComponentState::kStopped);  // not shutdown_on_exit: ignored
  std::thread finish([&] {
    // Unheard for a while (a link down): logged, and when heard again; not the end.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    hb.SilenceRemote("explorer");
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
    // Stopped by its launcher (a restart): not the end.
    hb.SetRemote("explorer", common::ComponentState::kStopping, "stopping: SIGTERM");
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    hb.SetRemote("explorer", common::ComponentState::kStopping, "stopping: finished: no reachable frontier left");
  });
  const auto t0 = std::chrono::steady_clock::now();
  const auto o = RunStack({Shell("sim", "sleep 30")}, hb, 20.0, {mapper, explorer}, /*remote_silent_s=*/0.3);
  finish.join();
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(o.exit_code, 0) << o.output;
  const auto silent = o.output.find("explorer on host laptop: no heartbeat for 0.");  // 0.3 s and a check's period
  const auto again = o.output.find("explorer on host laptop: heard again (stopping)");
  EXPECT_NE(silent, std::string::npos) << o.output;
  EXPECT_NE(again, std::string::npos) << o.output;
  EXPECT_LT(silent, again) << o.output;
  EXPECT_NE(o.output.find("s (the last: active)", silent), std::string::npos) << o.output;
  EXPECT_EQ(o.output.find("mapper on host laptop: no heartbeat"), std::string::npos) << "not shutdown_on_exit";
  EXPECT_NE(o.output.find("shutting down: explorer on host laptop ended"), std::string::npos) << o.output;
  EXPECT_GT(s, 1.2) << "ended before the explorer stopped";
  EXPECT_LT(s, 8.0);
}

TEST(Launcher, ABareExecutableNameIsFoundBesideTheLauncherFirst) {
  ralc::testing::TempDir dir;
  const auto tool = dir.Write("mytool", "#!/bin/sh\necho beside\n");
  chmod(tool.c_str(), 0755);
  FakeHeartbeats hb;
  StackSpec stack;
  stack.name = "t";
  LaunchOptions options;
  options.bin_dir = dir.path();
  Launcher launcher(stack, options, hb, std::tmpfile());
  ProcessSpec p;
  p.name = "x";
  p.executable = "mytool";
  EXPECT_EQ(launcher.CommandFor(p).program, tool);
  p.executable = "sh";
  EXPECT_EQ(launcher.CommandFor(p).program, "sh") << "not beside: left to PATH";
}

}  // namespace
}  // namespace ralc::launch
