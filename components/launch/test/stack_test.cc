#include "components/launch/core/stack.h"

#include <gtest/gtest.h>

#include "components/common/core/errors.h"
#include "tests/support/harness.h"

namespace ralc::launch {
namespace {

using ralc::testing::TempDir;

std::string ErrorOf(const TempDir& dir, const std::string& yaml) {
  try {
    LoadStack(dir.Write("stack.yaml", yaml));
  } catch (const common::InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Stack, ReadsProcessesWithDefaultsAndResolvesPaths) {
  TempDir dir;
  dir.Write("cfg/a.yaml", "{}\n");
  const auto path = dir.Write("stacks/s.yaml",
                              "name: s\nprocesses:\n"
                              "  - name: a\n    component: demo_talker\n    config: ../cfg/a.yaml\n"
                              "    restart: {policy: on-failure, max_retries: 5}\n"
                              "  - name: b\n    executable: sleep\n    args: ['1']\n    env: {X: '1'}\n");
  const StackSpec s = LoadStack(path);
  ASSERT_EQ(s.processes.size(), 2u);
  EXPECT_EQ(s.domain, -1);
  const auto& a = s.processes[0];
  EXPECT_EQ(a.config, dir.path() + "/cfg/a.yaml");
  EXPECT_TRUE(a.waits_for_heartbeat());
  EXPECT_EQ(a.restart.policy, "on-failure");
  EXPECT_EQ(a.restart.max_retries, 5);
  EXPECT_DOUBLE_EQ(a.restart.delay_s, 1.0);
  const auto& b = s.processes[1];
  EXPECT_FALSE(b.waits_for_heartbeat());
  EXPECT_EQ(b.args, std::vector<std::string>{"1"});
  EXPECT_EQ(b.env.at("X"), "1");
}

TEST(Stack, NameDefaultsToTheFileStem) {
  TempDir dir;
  const auto path = dir.Write("robot.yaml", "processes:\n  - {name: a, executable: 'true'}\n");
  EXPECT_EQ(LoadStack(path).name, "robot");
}

TEST(Stack, BadStacksNameFileAndKey) {
  TempDir dir;
  EXPECT_NE(ErrorOf(dir, "processes: []\n").find("key 'processes': a stack needs at least one process"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, "procs: []\n").find("key 'procs': unknown key"), std::string::npos);
  EXPECT_NE(ErrorOf(dir, "processes:\n  - {name: a, component: x, executable: y}\n")
                .find("key 'processes[0].component': give exactly one"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, "processes:\n  - {component: x}\n").find("key 'processes[0].name': missing"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, "processes:\n  - {name: 'a b', component: x}\n").find("may only contain"), std::string::npos);
  EXPECT_NE(ErrorOf(dir, "processes:\n  - {name: a, component: x}\n  - {name: a, component: y}\n")
                .find("duplicate process name 'a'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, "processes:\n  - {name: a, component: x, config: nope.yaml}\n")
                .find("key 'processes[0].config': file not found"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, "processes:\n  - {name: a, component: x, restart: {policy: sometimes}}\n")
                .find("key 'processes[0].restart.policy': expected one of never|on-failure|on-abnormal|always"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, "domain: 999\nprocesses:\n  - {name: a, component: x}\n").find("key 'domain': out of range"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, "processes:\n  - {name: a, executable: ./missing.sh}\n").find("file not found"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, "processes: [\n").find("malformed YAML"), std::string::npos);
  EXPECT_NE(ErrorOf(dir, "processes:\n  - {name: a, component: x, ready_timeout_s: fast}\n")
                .find("stack.yaml:2: key 'processes[0].ready_timeout_s': expected a number"),
            std::string::npos)
      << ErrorOf(dir, "processes:\n  - {name: a, component: x, ready_timeout_s: fast}\n");
}

// A robot + laptop stack: each host gets its own processes, in order, and its own profile.
TEST(Stack, SelectsTheProcessesOfOneHost) {
  TempDir dir;
  dir.Write("profiles/peers.xml", "<dds/>\n");
  dir.Write("profiles/stack.xml", "<dds/>\n");
  const auto path = dir.Write("stacks/two.yaml",
                              "profile: ../profiles/stack.xml\n"
                              "hosts:\n  - {name: robot, profile: ../profiles/peers.xml}\n  - {name: laptop}\n"
                              "processes:\n"
                              "  - {name: sim, component: sim_bridge, host: robot}\n"
                              "  - {name: mapper, component: mapper, host: laptop}\n"
                              "  - {name: vio, component: vio, host: robot}\n");
  const StackSpec s = LoadStack(path);
  ASSERT_EQ(s.hosts.size(), 2u);
  EXPECT_EQ(s.hosts[0].profile, dir.path() + "/profiles/peers.xml");

  const StackSpec robot = SelectHost(s, "robot");
  ASSERT_EQ(robot.processes.size(), 2u);
  EXPECT_EQ(robot.processes[0].name, "sim");
  EXPECT_EQ(robot.processes[1].name, "vio");
  EXPECT_EQ(robot.profile, dir.path() + "/profiles/peers.xml");
  const StackSpec laptop = SelectHost(s, "laptop");
  ASSERT_EQ(laptop.processes.size(), 1u);
  EXPECT_EQ(laptop.profile, dir.path() + "/profiles/stack.xml") << "a host without a profile uses the stack's";
  const StackSpec all = SelectHost(s, "all");
  EXPECT_EQ(all.processes.size(), 3u);
  EXPECT_EQ(all.profile, dir.path() + "/profiles/stack.xml");

  auto error = [&](const StackSpec& stack, const std::string& host) -> std::string {
    try {
      SelectHost(stack, host);
    } catch (const common::InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(error(s, "").find("runs on several hosts (robot, laptop): choose this machine's with --host NAME"),
            std::string::npos)
      << error(s, "");
  EXPECT_NE(error(s, "kitchen").find("--host kitchen: no such host (hosts: robot, laptop)"), std::string::npos);
  const StackSpec single = LoadStack(dir.Write("stacks/one.yaml", "processes:\n  - {name: a, component: x}\n"));
  EXPECT_EQ(SelectHost(single, "").processes.size(), 1u);
  EXPECT_EQ(SelectHost(single, "all").processes.size(), 1u);
  EXPECT_NE(error(single, "robot").find("this stack declares no hosts"), std::string::npos);
}

TEST(Stack, BadHostsNameTheKey) {
  TempDir dir;
  const std::string hosts = "hosts:\n  - {name: robot}\n  - {name: laptop}\n";
  EXPECT_NE(ErrorOf(dir, hosts + "processes:\n  - {name: a, component: x}\n")
                .find("key 'processes[0].host': missing: process 'a' of a multi-host stack names its host (one of "
                      "robot, laptop)"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, hosts + "processes:\n  - {name: a, component: x, host: lab}\n")
                .find("key 'processes[0].host': unknown host 'lab' (hosts: robot, laptop)"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, "processes:\n  - {name: a, component: x, host: robot}\n").find("the stack declares no hosts"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, "hosts:\n  - {name: r}\n  - {name: r}\nprocesses:\n  - {name: a, component: x, host: r}\n")
                .find("duplicate host name 'r'"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, "hosts:\n  - {name: all}\nprocesses:\n  - {name: a, component: x, host: all}\n")
                .find("'all' is reserved"),
            std::string::npos);
  EXPECT_NE(ErrorOf(dir, "hosts:\n  - {name: r, profile: nope.xml}\nprocesses:\n  - {name: a, component: x, host: r}\n")
                .find("key 'hosts[0].profile': file not found"),
            std::string::npos);
}

TEST(Stack, MissingFile) {
  try {
    LoadStack("/nonexistent/stack.yaml");
    FAIL();
  } catch (const common::InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent/stack.yaml");
  }
}

}  // namespace
}  // namespace ralc::launch
