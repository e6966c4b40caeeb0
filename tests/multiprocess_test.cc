// Real binaries in separate processes, each test on its own DDS domain, bounded in time, and checked for
// leftovers (processes and /dev/shm files) afterwards.
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "components/launch/core/shm_janitor.h"
#include "tests/support/harness.h"

namespace ralc {
namespace {

using namespace std::chrono_literals;
using ralc::testing::Bin;
using ralc::testing::OutputWatcher;
using ralc::testing::TestDomain;

// Reads a child's merged output as it comes, so a test can wait for a line.
bool Alive(int pid) { return kill(pid, 0) == 0; }

TEST(MultiProcess, AllMessagesArriveIntactBetweenTwoProcesses) {
  const int domain = TestDomain(0);
  const auto shm_before = ralc::testing::ShmFiles();
  const std::string d = std::to_string(domain);
  launch::RunResult listener, talker;
  std::thread lt([&] {
    listener = ralc::testing::Run(Bin("ralc_demo_listener"),
                                  {"--domain", d, "--set", "expect=200", "--set", "timeout_s=60", "--set",
                                   "print_every=50", "--max-runtime", "90"},
                                  100);
  });
  std::thread tt([&] {
    talker = ralc::testing::Run(Bin("ralc_demo_talker"),
                                {"--domain", d, "--set", "samples=200", "--set", "rate_hz=200", "--set",
                                 "payload_bytes=20000", "--max-runtime", "90"},
                                100);
  });
  lt.join();
  tt.join();
  EXPECT_EQ(listener.status.code, 0) << listener.output;
  EXPECT_FALSE(listener.timed_out);
  EXPECT_NE(listener.output.find("received 200/200 intact"), std::string::npos) << listener.output;
  EXPECT_EQ(listener.output.find("corrupted"), std::string::npos) << listener.output;
  EXPECT_EQ(talker.status.code, 0) << talker.output;
  EXPECT_NE(talker.output.find("sent 200/200"), std::string::npos);
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, domain), std::vector<std::string>{});
}

TEST(MultiProcess, SigtermStopsAComponentCleanly) {
  const int domain = TestDomain(1);
  const auto shm_before = ralc::testing::ShmFiles();
  launch::ChildProcess child(
      {Bin("ralc_demo_listener"), {"--domain", std::to_string(domain), "--set", "expect=0"}, {}});
  OutputWatcher out(child);
  ASSERT_FALSE(out.WaitFor("active \\(domain", 20s).empty()) << out.Text();
  child.Signal(SIGTERM);
  const auto status = child.Wait(10.0);
  out.Drain(2s);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(status->success()) << status->ToString();
  EXPECT_NE(out.Text().find("stopping: SIGTERM"), std::string::npos) << out.Text();
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, domain), std::vector<std::string>{});
}

// Under systemd (Type=notify, WatchdogSec=): READY=1 once active, WATCHDOG=1 with each heartbeat,
// STOPPING=1 on SIGTERM, sent to $NOTIFY_SOCKET (deploy/systemd/ralc@.service.in).
TEST(MultiProcess, AComponentNotifiesSystemdReadyWatchdogAndStopping) {
  const int domain = TestDomain(1);
  const auto shm_before = ralc::testing::ShmFiles();
  const std::string path = "/tmp/ralc_notify_" + std::to_string(getpid());
  unlink(path.c_str());
  const int fd = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
  ASSERT_EQ(bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr), 0) << strerror(errno);
  auto receive = [&](std::chrono::milliseconds timeout) {
    pollfd p{fd, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(timeout.count())) <= 0) return std::string();
    char buf[512];
    const ssize_t n = recv(fd, buf, sizeof buf, 0);
    return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  };
  launch::ChildProcess child({Bin("ralc_demo_listener"),
                              {"--domain", std::to_string(domain), "--set", "expect=0", "--max-runtime", "30"},
                              {{"NOTIFY_SOCKET", path}}});
  OutputWatcher out(child);
  EXPECT_EQ(receive(20s), "READY=1\nSTATUS=active") << out.Text();
  EXPECT_EQ(receive(3s), "WATCHDOG=1") << "with the next heartbeat (1 s)";
  EXPECT_EQ(receive(3s), "WATCHDOG=1");
  child.Signal(SIGTERM);
  EXPECT_EQ(receive(10s), "STOPPING=1\nSTATUS=stopping: SIGTERM");
  const auto status = child.Wait(10.0);
  ASSERT_TRUE(status.has_value());
  EXPECT_TRUE(status->success()) << status->ToString();

  // A launcher passes no notify socket on: its children are not the unit's main process.
  const auto r = ralc::testing::Run(Bin("ralc"),
                                    {"launch", ralc::testing::SourcePath("deploy/stacks/demo.yaml"), "--domain",
                                     std::to_string(domain), "--max-runtime", "60"},
                                    90, {{"NOTIFY_SOCKET", path}});
  EXPECT_EQ(r.status.code, 0) << r.output;
  EXPECT_EQ(receive(100ms), "") << "a launched child notified systemd";
  close(fd);
  unlink(path.c_str());
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, domain), std::vector<std::string>{});
}

TEST(MultiProcess, LaunchRestartsAKilledChildAndAHungOne) {
  const int domain = TestDomain(2);
  const auto shm_before = ralc::testing::ShmFiles();
  ralc::testing::TempDir dir;
  const auto stack = dir.Write("stack.yaml", R"(name: restart_test
processes:
  - name: listener
    component: demo_listener
    args: ["--set", "expect=0"]
    heartbeat_timeout_s: 2.0
    stop_timeout_s: 0.5
    restart: {policy: on-failure, delay_s: 0.2, max_retries: 3}
  - name: talker
    component: demo_talker
    args: ["--set", "samples=0", "--set", "rate_hz=20"]
)");
  const std::string report = dir.path() + "/report.json";
  launch::ChildProcess launcher(
      {Bin("ralc"),
       {"launch", stack, "--domain", std::to_string(domain), "--report", report, "--max-runtime", "120"},
       {}});
  OutputWatcher out(launcher);
  auto m = out.WaitFor("started listener \\(pid ([0-9]+)\\)", 20s);
  ASSERT_FALSE(m.empty()) << out.Text();
  const int first_pid = std::stoi(m[1]);
  ASSERT_FALSE(out.WaitFor("talker is ready", 20s).empty()) << out.Text();
  const auto first_ports = launch::PortLockFilesOf(first_pid);
  ASSERT_FALSE(first_ports.empty()) << "the listener opened no shared-memory port";

  // Killed: restarted by policy.
  kill(first_pid, SIGKILL);
  ASSERT_FALSE(out.WaitFor("listener failed: killed by signal 9", 10s).empty()) << out.Text();
  ASSERT_FALSE(out.WaitFor("restarting listener in 0.2 s \\(restart 1 of 3\\)", 10s).empty()) << out.Text();
  m = out.WaitFor("started listener \\(pid ([0-9]+)\\)", 10s);
  ASSERT_FALSE(m.empty()) << out.Text();
  const int second_pid = std::stoi(m[1]);
  EXPECT_NE(second_pid, first_pid);
  ASSERT_FALSE(out.WaitFor("listener is ready", 20s).empty()) << out.Text();
  // The killed listener's ports were held by the launcher: the new one took fresh ports, so that the peers'
  // mappings of the old ones (Fast DDS 2.9 keeps writing into them) cannot cut it off.
  EXPECT_NE(out.Text().find("holding shared-memory port(s)"), std::string::npos) << out.Text();
  for (const auto& port : launch::PortLockFilesOf(second_pid)) {
    EXPECT_EQ(std::count(first_ports.begin(), first_ports.end(), port), 0) << port << " reused";
  }

  // Hung (stopped): its heartbeat goes silent, the launcher kills and restarts it.
  kill(second_pid, SIGSTOP);
  ASSERT_FALSE(out.WaitFor("stopping listener: unresponsive", 15s).empty()) << out.Text();
  ASSERT_FALSE(out.WaitFor("did not stop within 0.5 s: SIGKILL", 10s).empty()) << out.Text();
  ASSERT_FALSE(out.WaitFor("restart 2 of 3", 10s).empty()) << out.Text();
  ASSERT_FALSE(out.WaitFor("listener is ready", 20s).empty()) << out.Text();

  launcher.Signal(SIGTERM);
  const auto status = launcher.Wait(30.0);
  out.Drain(5s);
  ASSERT_TRUE(status.has_value()) << out.Text();
  EXPECT_EQ(status->code, 0) << out.Text();

  const auto j = nlohmann::json::parse(std::ifstream(report));
  ASSERT_EQ(j["processes"].size(), 2u);
  EXPECT_EQ(j["processes"][0]["name"], "listener");
  EXPECT_EQ(j["processes"][0]["starts"], 3);
  EXPECT_EQ(j["processes"][0]["restarts"], 2);
  EXPECT_EQ(j["processes"][1]["starts"], 1);
  EXPECT_EQ(j["processes"][1]["restarts"], 0);
  EXPECT_EQ(j["reason"], "interrupted");
  for (const auto& proc : j["processes"]) {
    for (const int pid : proc["pids"]) EXPECT_FALSE(Alive(pid)) << "pid " << pid << " outlived the launcher";
  }
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, domain), std::vector<std::string>{});
}

// One stack, two hosts, two launches (here on one machine, the localhost profile): each starts its host's
// processes; the listener (robot, shutdown_on_exit) ends the robot's launch when it has everything, and the
// laptop's launch follows from the listener's last heartbeat (docs/deploy.md).
TEST(MultiProcess, TheTwoHostsOfAStackRunAsTwoLaunchesAndEndTogether) {
  const int domain = TestDomain(4);
  const auto shm_before = ralc::testing::ShmFiles();
  ralc::testing::TempDir dir;
  const auto stack = dir.Write("stack.yaml", R"(name: two_hosts
hosts:
  - {name: robot}
  - {name: laptop}
processes:
  - name: listener
    host: robot
    component: demo_listener
    args: ["--set", "expect=20"]
    shutdown_on_exit: true
  - name: talker
    host: laptop
    component: demo_talker
    args: ["--set", "samples=0", "--set", "rate_hz=20"]
  - name: idle
    host: laptop
    executable: sleep
    args: ["60"]
)");
  auto launch = [&](const std::string& host) {
    return std::make_unique<launch::ChildProcess>(launch::SpawnSpec{
        Bin("ralc"), {"launch", stack, "--host", host, "--domain", std::to_string(domain), "--max-runtime", "60"}, {}});
  };
  auto laptop = launch("laptop");
  OutputWatcher laptop_out(*laptop);
  auto robot = launch("robot");
  OutputWatcher robot_out(*robot);
  const auto robot_status = robot->Wait(60.0);
  robot_out.Drain(2s);
  ASSERT_TRUE(robot_status.has_value()) << robot_out.Text();
  EXPECT_EQ(robot_status->code, 0) << robot_out.Text();
  EXPECT_NE(robot_out.Text().find("host robot: 1 process(es)"), std::string::npos) << robot_out.Text();
  EXPECT_NE(robot_out.Text().find("shutting down: listener ended (exit code 0)"), std::string::npos)
      << robot_out.Text();
  const auto laptop_status = laptop->Wait(20.0);
  laptop_out.Drain(2s);
  ASSERT_TRUE(laptop_status.has_value()) << laptop_out.Text();
  EXPECT_EQ(laptop_status->code, 0) << laptop_out.Text();
  EXPECT_NE(laptop_out.Text().find("host laptop: 2 process(es)"), std::string::npos) << laptop_out.Text();
  EXPECT_NE(laptop_out.Text().find("shutting down: listener on host robot ended"), std::string::npos)
      << laptop_out.Text();
  EXPECT_EQ(laptop_out.Text().find("[listener]"), std::string::npos) << "the robot's process ran on the laptop";
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, domain), std::vector<std::string>{});
}

TEST(MultiProcess, DemoStackRunsToCompletion) {
  const int domain = TestDomain(3);
  const auto r = ralc::testing::Run(Bin("ralc"),
                                    {"launch", ralc::testing::SourcePath("deploy/stacks/demo.yaml"), "--domain",
                                     std::to_string(domain), "--max-runtime", "60"},
                                    90);
  EXPECT_EQ(r.status.code, 0) << r.output;
  EXPECT_NE(r.output.find("[listener]"), std::string::npos);
  EXPECT_NE(r.output.find("received 30/30 intact"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("shutting down: listener ended (exit code 0)"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace ralc
