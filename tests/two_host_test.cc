// Robot and laptop as two network namespaces joined by a veth pair (made and removed here; addresses inside
// them only): a frontier exploration of the small two_rooms plan, its robot processes in one namespace and
// its laptop processes in the other, each side started by its own `ralc launch --host`, runs to
// completion through a discovery server, and again with multicast discovery inside the namespaces. The
// monitoring CLI, a super-client of the discovery server, sees the processes of both hosts. And once more
// with DDS Security on both hosts.
// Needs root (network namespaces), iproute2 and fast-discovery-server (fastdds-tools); skips otherwise.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "components/launch/core/process.h"
#include "tests/support/harness.h"

namespace ralc {
namespace {

using namespace std::chrono_literals;
using ralc::testing::Bin;
using ralc::testing::OutputWatcher;
using ralc::testing::SourcePath;
using ralc::testing::TestDomain;

bool OnPath(const std::string& program) {
  return ralc::testing::Run("/bin/sh", {"-c", "command -v " + program}, 10).status.success();
}

std::string Ip(const std::vector<std::string>& args) {
  const auto r = ralc::testing::Run("ip", args, 20);
  if (!r.status.success()) {
    std::string cmd = "ip";
    for (const auto& a : args) cmd += " " + a;
    throw std::runtime_error(cmd + ": " + r.output);
  }
  return r.output;
}

// Two namespaces, "robot" 10.201.D.1 and "laptop" 10.201.D.2, a veth pair between them, loopback up and a
// multicast route in each. Removed (with whatever still runs inside) when the object goes.
class TwoHosts {
 public:
  explicit TwoHosts(int domain)
      : robot_("ralc" + std::to_string(domain) + "r"),
        laptop_("ralc" + std::to_string(domain) + "l"),
        subnet_("10.201." + std::to_string(domain) + ".") {
    Remove();  // left by an earlier run that was killed
    Ip({"netns", "add", robot_});
    Ip({"netns", "add", laptop_});
    Ip({"link", "add", robot_, "type", "veth", "peer", "name", laptop_});
    for (const auto& [ns, last] : {std::pair{robot_, "1"}, std::pair{laptop_, "2"}}) {
      Ip({"link", "set", ns, "netns", ns});
      Ip({"-n", ns, "addr", "add", subnet_ + last + "/24", "dev", ns});
      Ip({"-n", ns, "link", "set", ns, "up"});
      Ip({"-n", ns, "link", "set", "lo", "up"});
      Ip({"-n", ns, "route", "add", "224.0.0.0/4", "dev", ns});
    }
  }
  ~TwoHosts() { Remove(); }
  const std::string& robot() const { return robot_; }
  const std::string& laptop() const { return laptop_; }
  std::string robot_address() const { return subnet_ + "1"; }
  std::string laptop_address() const { return subnet_ + "2"; }
  // Packets the robot's end of the veth sent: the two hosts did talk over it.
  long RobotTxPackets() const {
    const auto r = ralc::testing::Run("ip", {"-n", robot_, "-s", "link", "show", robot_}, 10);
    std::istringstream in(r.output);
    std::string line;
    while (std::getline(in, line)) {
      if (line.find("TX:") != std::string::npos && std::getline(in, line)) {
        std::istringstream nums(line);
        long bytes = 0, packets = 0;
        nums >> bytes >> packets;
        return packets;
      }
    }
    return -1;
  }

 private:
  void Remove() const {
    for (const auto& ns : {robot_, laptop_}) {
      const auto pids = ralc::testing::Run("ip", {"netns", "pids", ns}, 10);
      std::istringstream in(pids.output);
      for (int pid; in >> pid;) kill(pid, SIGKILL);
      ralc::testing::Run("ip", {"netns", "del", ns}, 10);
    }
  }
  std::string robot_, laptop_, subnet_;
};

// The exploration stack, split: sim_bridge, vio, sensing, pose_graph and navigator on the robot; mapper,
// frontier_planner and the explorer on the laptop (deploy/stacks/ralc_robot_laptop.yaml's split, with
// the plain frontier method on a small plan).
// `lockstep` false: free running at real time (the simulator at 1x); `sensing_report`: where sensing
// writes its report.
std::string StackYaml(bool lockstep = true, const std::string& sensing_report = "") {
  auto proc = [&](const std::string& name, const std::string& host, const std::string& extra = "") {
    std::string args = lockstep ? "\"--lockstep\"" + extra : extra.empty() ? "" : extra.substr(2);
    return "  - name: " + name + "\n    host: " + host + "\n    component: " + name +
           "\n    config: " + SourcePath("deploy/config/" + name + ".yaml") + "\n    args: [" + args + "]\n";
  };
  const std::string sensing_extra = sensing_report.empty() ? "" : ", \"--set\", \"report_json=" + sensing_report + "\"";
  const std::string sim =
      lockstep ? SourcePath("deploy/config/sim_bridge.lockstep.yaml") +
                     "\n    args: [\"--set\", \"plan=two_rooms\", \"--set\", \"sim.seed=1\", \"--set\", "
                     "\"max_sim_time_s=600\", \"--set\", \"lockstep.components=[vio, sensing, pose_graph, navigator, "
                     "mapper, frontier_planner, explorer]\"]\n"
               : SourcePath("deploy/config/sim_bridge.yaml") +
                     "\n    args: [\"--set\", \"plan=two_rooms\", \"--set\", \"sim.seed=1\", \"--set\", "
                     "\"max_sim_time_s=600\", \"--set\", \"real_time_factor=1\"]\n";
  return "name: two_hosts\nhosts:\n  - {name: robot}\n  - {name: laptop}\nprocesses:\n" + proc("vio", "robot") +
         proc("sensing", "robot", sensing_extra) + proc("pose_graph", "robot") + proc("navigator", "robot") +
         proc("mapper", "laptop") + proc("frontier_planner", "laptop") +
         proc("explorer", "laptop", ", \"--set\", \"explorer.method=frontier\"") + "    shutdown_on_exit: true\n" +
         "  - name: sim_bridge\n    host: robot\n    component: sim_bridge\n    config: " + sim;
}

std::unique_ptr<launch::ChildProcess> InNamespace(const std::string& ns, const std::string& program,
                                                  const std::vector<std::string>& args) {
  std::vector<std::string> all = {"netns", "exec", ns, program};
  all.insert(all.end(), args.begin(), args.end());
  return std::make_unique<launch::ChildProcess>(launch::SpawnSpec{"ip", all, {}});
}

// fast-discovery-server's own profile: the SERVER at `address`:`port`, UDP on that address only. Its default
// transports add shared memory, whose files (under domain 0's ports, whatever the clients' domain) live in
// the /dev/shm every namespace shares, and SIGTERM ends it without removing them.
std::string ServerProfile(const std::string& path, const std::string& address, int port) {
  std::ofstream(path) << R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>)"
                      << address << R"(</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="discovery_server" is_default_profile="true">
      <rtps>
        <prefix>44.53.00.5f.45.50.52.4f.53.49.4d.41</prefix>
        <builtin>
          <discovery_config><discoveryProtocol>SERVER</discoveryProtocol></discovery_config>
          <metatrafficUnicastLocatorList>
            <locator><udpv4><address>)"
                      << address << "</address><port>" << port << R"(</port></udpv4></locator>
          </metatrafficUnicastLocatorList>
        </builtin>
        <userTransports><transport_id>udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
)";
  return path;
}

std::string MakeProfile(const std::string& path, const std::vector<std::string>& args) {
  std::vector<std::string> all = {"profile", "make", "-o", path};
  all.insert(all.end(), args.begin(), args.end());
  const auto r = ralc::testing::Run(Bin("ralc"), all, 30);
  if (!r.status.success()) throw std::runtime_error("ralc profile make: " + r.output);
  return path;
}

// The pretty-printed JSON array in `text` ("[" and "]" on lines of their own), whatever log lines come
// before or after it ("" when there is none).
std::string JsonArrayIn(const std::string& text) {
  const std::string t = "\n" + text;
  const auto begin = t.find("\n[\n");
  if (begin == std::string::npos) return "";
  const auto end = t.find("\n]", begin + 2);
  if (end == std::string::npos) return "";
  return t.substr(begin + 1, end + 2 - (begin + 1));
}

struct Outcome {
  std::string robot, laptop, nodes;
};

// Explores with the two launches, laptop first; `tools_profile`: also list the nodes from the laptop while
// the exploration runs.
Outcome Explore(const TwoHosts& hosts, int domain, const std::string& stack, const std::string& robot_profile,
                const std::string& laptop_profile, const std::string& tools_profile = "",
                const std::string& security_dir = "") {
  const std::string d = std::to_string(domain);
  auto launch = [&](const std::string& ns, const std::string& host, const std::string& profile) {
    std::vector<std::string> args = {"launch",   stack, "--host",        host, "--profile", profile,
                                     "--domain", d,     "--max-runtime", "240"};
    if (!security_dir.empty()) args.insert(args.end(), {"--security", security_dir});
    return InNamespace(ns, Bin("ralc"), args);
  };
  Outcome o;
  auto laptop = launch(hosts.laptop(), "laptop", laptop_profile);
  OutputWatcher laptop_out(*laptop);
  EXPECT_FALSE(laptop_out.WaitFor("explorer is ready", 60s).empty()) << laptop_out.Text();
  auto robot = launch(hosts.robot(), "robot", robot_profile);
  OutputWatcher robot_out(*robot);
  if (!tools_profile.empty()) {
    // Every process of both hosts sends heartbeats well before the plan is explored.
    EXPECT_FALSE(robot_out.WaitFor("sim_bridge is ready", 60s).empty()) << robot_out.Text();
    std::this_thread::sleep_for(2s);
    const auto r = ralc::testing::Run("ip",
                                      {"netns", "exec", hosts.laptop(), Bin("ralc"), "node", "list", "--json",
                                       "--profile", tools_profile, "--domain", d},
                                      60);
    o.nodes = r.output;
  }
  const auto robot_status = robot->Wait(300.0);
  robot_out.Drain(5s);
  const auto laptop_status = laptop->Wait(60.0);
  laptop_out.Drain(5s);
  o.robot = robot_out.Text();
  o.laptop = laptop_out.Text();
  EXPECT_TRUE(robot_status && robot_status->code == 0) << o.robot;
  EXPECT_TRUE(laptop_status && laptop_status->code == 0) << o.laptop;
  return o;
}

void ExpectExploredAndEndedTogether(const Outcome& o) {
  // The explorer (laptop) finished the plan; the robot's launch ended on its last heartbeat.
  // Both hosts' output when it did not: a laptop failing for want of data is often the robot's doing.
  EXPECT_NE(o.laptop.find("finished: no reachable frontier left"), std::string::npos)
      << o.laptop << "\n----- the robot's launch -----\n"
      << o.robot;
  EXPECT_NE(o.laptop.find("shutting down: explorer ended (exit code 0)"), std::string::npos) << o.laptop;
  EXPECT_NE(o.robot.find("shutting down: explorer on host laptop ended"), std::string::npos) << o.robot;
  EXPECT_EQ(o.robot.find("[explorer]"), std::string::npos);
  EXPECT_EQ(o.laptop.find("[sim_bridge]"), std::string::npos);
}

class TwoHostTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (geteuid() != 0) GTEST_SKIP() << "needs root for network namespaces";
    if (!OnPath("ip")) GTEST_SKIP() << "needs iproute2 (ip)";
    if (!OnPath("fast-discovery-server")) GTEST_SKIP() << "needs fast-discovery-server (fastdds-tools)";
  }
};

TEST_F(TwoHostTest, ExploresThroughADiscoveryServerAndToolsSeeBothHosts) {
  const int domain = TestDomain(0);
  TwoHosts hosts(domain);
  ralc::testing::TempDir dir;
  const auto stack = dir.Write("stack.yaml", StackYaml());
  const std::string server = hosts.laptop_address();
  const auto robot = MakeProfile(dir.path() + "/robot.xml",
                                 {"--discovery", "client", "--address", hosts.robot_address(), "--server", server});
  const auto laptop =
      MakeProfile(dir.path() + "/laptop.xml", {"--discovery", "client", "--address", server, "--server", server});
  const auto tools =
      MakeProfile(dir.path() + "/tools.xml", {"--discovery", "super-client", "--address", server, "--server", server});
  const auto shm_before = ralc::testing::ShmFiles();
  auto ds = InNamespace(
      hosts.laptop(), "fast-discovery-server",
      {"-i", "0", "-l", server, "-p", "11811", "-x", ServerProfile(dir.path() + "/server.xml", server, 11811)});
  OutputWatcher ds_out(*ds);
  ASSERT_FALSE(ds_out.WaitFor("Server is running", 20s).empty()) << ds_out.Text();
  // Its profile must not have made it a plain (SIMPLE) participant.
  EXPECT_FALSE(ds_out.WaitFor("Participant Type: +SERVER", 10s).empty()) << ds_out.Text();

  const long tx_before = hosts.RobotTxPackets();
  const Outcome o = Explore(hosts, domain, stack, robot, laptop, tools);
  ExpectExploredAndEndedTogether(o);
  EXPECT_GT(hosts.RobotTxPackets() - tx_before, 1000) << "the hosts did not talk over the veth";

  // The super-client saw both hosts' processes, named by the stack's hosts.
  const std::string array = JsonArrayIn(o.nodes);
  ASSERT_FALSE(array.empty()) << o.nodes;
  const auto nodes = nlohmann::json::parse(array);
  std::set<std::string> robot_nodes, laptop_nodes;
  for (const auto& n : nodes) (n["host"] == "robot" ? robot_nodes : laptop_nodes).insert(n["name"].get<std::string>());
  EXPECT_EQ(robot_nodes, (std::set<std::string>{"vio", "sensing", "pose_graph", "navigator", "sim_bridge"})) << o.nodes;
  EXPECT_EQ(laptop_nodes, (std::set<std::string>{"mapper", "frontier_planner", "explorer"})) << o.nodes;
  ds->Signal(SIGINT);  // its clean shutdown (SIGTERM kills it outright)
  const auto ds_status = ds->Wait(10.0);
  EXPECT_TRUE(ds_status && ds_status->code == 0) << ds_out.Text();
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, domain), std::vector<std::string>{});
}

// SIMPLE discovery inside the namespaces, by multicast or by unicast to both hosts' addresses, with the
// credentials of `security_dir` on both hosts when it is given.
void ExploreWithSimpleDiscovery(int domain, const std::string& security_dir, bool unicast = false) {
  TwoHosts hosts(domain);
  ralc::testing::TempDir dir;
  const auto stack = dir.Write("stack.yaml", StackYaml());
  auto args = [&](const std::string& address) {
    std::vector<std::string> a = {"--discovery", unicast ? "unicast" : "multicast", "--address", address};
    if (unicast) a.insert(a.end(), {"--peer", hosts.robot_address(), "--peer", hosts.laptop_address()});
    return a;
  };
  const auto robot = MakeProfile(dir.path() + "/robot.xml", args(hosts.robot_address()));
  const auto laptop = MakeProfile(dir.path() + "/laptop.xml", args(hosts.laptop_address()));
  const auto shm_before = ralc::testing::ShmFiles();
  const long tx_before = hosts.RobotTxPackets();
  const Outcome o = Explore(hosts, domain, stack, robot, laptop, "", security_dir);
  ExpectExploredAndEndedTogether(o);
  if (!security_dir.empty()) {
    EXPECT_NE(o.robot.find("DDS Security"), std::string::npos) << o.robot;
  }
  EXPECT_GT(hosts.RobotTxPackets() - tx_before, 1000) << "the hosts did not talk over the veth";
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, domain), std::vector<std::string>{});
}

TEST_F(TwoHostTest, ExploresWithMulticastDiscoveryInsideTheNamespaces) {
  ExploreWithSimpleDiscovery(TestDomain(1), "");
}

// DDS Security across the two hosts (docs/security.md): both launches with the same credentials; the
// robot's processes and the laptop's authenticate and encrypt over the veth. Opt-in: neither discovery is
// reliable enough yet for the test command (2026-12-24: multicast stalled 1 of 3 runs, Fast DDS 2.9's
// duplicate announcement processing; unicast failed 1 of 12, the simulator ticking before secured
// matching was done).
void ExploreSecured(int domain, bool unicast) {
  if (!OnPath("openssl")) GTEST_SKIP() << "needs the openssl command";
  if (std::getenv("RALC_TEST_SECURED_TWO_HOST") == nullptr) {
    GTEST_SKIP() << "set RALC_TEST_SECURED_TWO_HOST=1 (opt-in; docs/security.md)";
  }
  ralc::testing::TempDir credentials;
  const auto init = ralc::testing::Run(Bin("ralc"), {"security", "init", credentials.path() + "/sec"}, 120);
  ASSERT_TRUE(init.status.success()) << init.output;
  ExploreWithSimpleDiscovery(domain, credentials.path() + "/sec", unicast);
}

TEST_F(TwoHostTest, ExploresSecuredWithMulticastDiscovery) { ExploreSecured(TestDomain(2), /*unicast=*/false); }

// Unicast discovery (no multicast at all): one receive path per announcement.
TEST_F(TwoHostTest, ExploresSecuredWithUnicastDiscovery) { ExploreSecured(TestDomain(4), /*unicast=*/true); }

// A robot <-> laptop partition (issue #12; docs/faults.md): in a real-time exploration (no lockstep: the
// simulator runs at 1x) the veth between the namespaces goes down for 10 s. The navigator (robot) hears
// no heartbeat from the explorer (laptop) and stops the robot within its heartbeat timeout (3 s); once
// the link is back the exploration goes on and finishes; mapping/submap (reliable, transient local, keyed
// by submap, the last version of each kept) loses no submap across it: the mapper has every submap sensing
// made (a submap updated while the link was down arrives once, at its last version: fewer messages).
TEST_F(TwoHostTest, APartitionStopsTheRobotAndTheExplorationGoesOnLosingNoSubmap) {
  const int domain = TestDomain(3);
  const std::string d = std::to_string(domain);
  TwoHosts hosts(domain);
  ralc::testing::TempDir dir;
  const std::string sensing_report = dir.path() + "/sensing.json";
  const auto stack = dir.Write("stack.yaml", StackYaml(/*lockstep=*/false, sensing_report));
  const auto robot_profile =
      MakeProfile(dir.path() + "/robot.xml", {"--discovery", "multicast", "--address", hosts.robot_address()});
  const auto laptop_profile =
      MakeProfile(dir.path() + "/laptop.xml", {"--discovery", "multicast", "--address", hosts.laptop_address()});
  const auto shm_before = ralc::testing::ShmFiles();
  auto launch = [&](const std::string& ns, const std::string& host, const std::string& profile) {
    return InNamespace(ns, Bin("ralc"),
                       {"launch", stack, "--host", host, "--profile", profile, "--domain", d, "--max-runtime", "420"});
  };
  auto laptop = launch(hosts.laptop(), "laptop", laptop_profile);
  OutputWatcher laptop_out(*laptop);
  ASSERT_FALSE(laptop_out.WaitFor("explorer is ready", 60s).empty()) << laptop_out.Text();
  auto robot = launch(hosts.robot(), "robot", robot_profile);
  OutputWatcher robot_out(*robot);
  // Under way: a frontier goal (after the look-around at the dock) that the navigator follows.
  ASSERT_FALSE(laptop_out.WaitFor("frontier goal", 120s).empty()) << robot_out.Text() << laptop_out.Text();
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(robot_out.Text().find("source_silent"), std::string::npos);
  const std::size_t before = robot_out.Text().size();
  Ip({"-n", hosts.robot(), "link", "set", hosts.robot(), "down"});
  const auto down = std::chrono::steady_clock::now();
  // The goal ends within the heartbeat timeout: stopped for the silent explorer (or reached before it).
  // (Looked for in what the robot printed since: OutputWatcher::WaitFor would find an older goal's end.)
  std::string how;
  const std::regex ended(R"(goal \d+: (source_silent|reached|unreachable|blocked|timeout|stuck))");
  while (how.empty() && std::chrono::steady_clock::now() < down + 9s) {
    std::smatch m;
    const std::string since = robot_out.Text().substr(before);
    if (std::regex_search(since, m, ended)) {
      how = m[1].str();
    } else {
      robot_out.WaitFor("\n", 200ms);
    }
  }
  const double stop_after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - down).count();
  std::this_thread::sleep_until(down + 10s);
  Ip({"-n", hosts.robot(), "link", "set", hosts.robot(), "up"});
  const std::size_t healed_at = robot_out.Text().size();
  EXPECT_FALSE(how.empty()) << "the navigator's goal did not end within 9 s of the partition\n" << robot_out.Text();
  EXPECT_LT(stop_after_s, 6.0) << how << " (heartbeat_timeout_s is 3 s)";
  std::printf("partition: the navigator's goal ended after %.1f s: %s\n", stop_after_s, how.c_str());

  const auto robot_status = robot->Wait(300.0);
  robot_out.Drain(5s);
  const auto laptop_status = laptop->Wait(60.0);
  laptop_out.Drain(5s);
  Outcome o{robot_out.Text(), laptop_out.Text(), ""};
  EXPECT_TRUE(robot_status && robot_status->code == 0) << o.robot;
  EXPECT_TRUE(laptop_status && laptop_status->code == 0) << o.laptop;
  ExpectExploredAndEndedTogether(o);
  if (::testing::Test::HasFailure()) std::printf("laptop:\n%s\n", o.laptop.c_str());
  // What the robot's launch saw of the explorer through the partition, and the warnings held back.
  for (const auto& line : ralc::testing::Lines(o.robot)) {
    if (line.find("[launch] explorer on host laptop: ") != std::string::npos ||
        line.find("more like it in the last") != std::string::npos) {
      std::printf("partition: robot: %s\n", line.c_str());
    }
  }
  // Goals reached after the partition: the exploration went on.
  EXPECT_NE(o.robot.find("reached goal", healed_at), std::string::npos) << o.robot;
  // Every submap message sensing sent reached the mapper across the partition.
  const auto report = nlohmann::json::parse(ralc::testing::ReadFile(sensing_report));
  const long made = report["submaps"].get<long>(), sent = report["submap_messages"].get<long>();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(o.laptop, m, std::regex(R"(\[mapper\] (\d+) submap messages \((\d+) submaps)")))
      << o.laptop;
  EXPECT_EQ(std::stol(m[2].str()), made) << "submaps sensing made";
  EXPECT_GT(made, 5);
  std::printf("partition: sensing made %ld submaps in %ld messages; the mapper has %s of them, from %s messages\n",
              made, sent, m[2].str().c_str(), m[1].str().c_str());
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, domain), std::vector<std::string>{});
}

}  // namespace
}  // namespace ralc
