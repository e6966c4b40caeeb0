// The default profile keeps DDS traffic on the loopback: two components talk inside a network namespace
// whose only other interface is one end of a veth pair, and the other end (in a second namespace) must
// receive nothing. A control run with a permissive profile (UDP on every interface) proves the probe
// sees traffic when there is some. Needs root and iproute2; both namespaces are removed afterwards.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <thread>

#include "tests/support/harness.h"

namespace ralc {
namespace {

using ralc::testing::Bin;
using ralc::testing::Run;

// Two namespaces joined by a veth pair with addresses inside them only; removed on destruction.
class NamespacePair {
 public:
  NamespacePair() {
    const std::string id = std::to_string(getpid() % 100000);
    a_ = "ralc_lo_a_" + id;
    b_ = "ralc_lo_b_" + id;
    va_ = "rla" + id;
    vb_ = "rlb" + id;
    ok_ = Ip({"netns", "add", a_}) && Ip({"netns", "add", b_});
    for (const auto& ns : {a_, b_}) {
      ok_ = ok_ && Exec(ns, {"sh", "-c",
                             "echo 1 > /proc/sys/net/ipv6/conf/all/disable_ipv6; "
                             "echo 1 > /proc/sys/net/ipv6/conf/default/disable_ipv6"});
    }
    ok_ = ok_ && Ip({"link", "add", va_, "type", "veth", "peer", "name", vb_}) &&
          Ip({"link", "set", va_, "netns", a_}) && Ip({"link", "set", vb_, "netns", b_}) &&
          Ip({"-n", a_, "addr", "add", "10.213.77.1/24", "dev", va_}) &&
          Ip({"-n", b_, "addr", "add", "10.213.77.2/24", "dev", vb_}) && Ip({"-n", a_, "link", "set", "lo", "up"}) &&
          Ip({"-n", b_, "link", "set", "lo", "up"}) && Ip({"-n", a_, "link", "set", va_, "up"}) &&
          Ip({"-n", b_, "link", "set", vb_, "up"});
  }
  ~NamespacePair() {
    Ip({"netns", "del", a_});
    Ip({"netns", "del", b_});
  }
  bool ok() const { return ok_; }
  const std::string& a() const { return a_; }

  // Packets the far end has received so far (from `ip -j -s link`, which needs no sysfs remount).
  long RxPackets() const {
    const auto r = Run("ip", {"-n", b_, "-j", "-s", "link", "show", "dev", vb_}, 10);
    if (!r.status.success()) return -1;
    try {
      return nlohmann::json::parse(r.output).at(0).at("stats64").at("rx").at("packets").get<long>();
    } catch (const std::exception&) {
      return -1;
    }
  }

  static bool Ip(const std::vector<std::string>& args) { return Run("ip", args, 10).status.success(); }
  // Runs in the namespace's network stack only (nsenter --net): unlike `ip netns exec` it remounts
  // nothing, so it also works where / is not a mount point (a chroot).
  static bool Exec(const std::string& ns, const std::vector<std::string>& cmd) {
    std::vector<std::string> args{"--net=/run/netns/" + ns};
    args.insert(args.end(), cmd.begin(), cmd.end());
    return Run("nsenter", args, 10).status.success();
  }

 private:
  std::string a_, b_, va_, vb_;
  bool ok_ = false;
};

launch::RunResult RunInNamespace(const std::string& ns, const std::vector<std::string>& cmd, double timeout_s) {
  std::vector<std::string> args{"--net=/run/netns/" + ns};
  args.insert(args.end(), cmd.begin(), cmd.end());
  return Run("nsenter", args, timeout_s);
}

TEST(LocalhostOnly, DefaultProfileSendsNothingBeyondLoopback) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to create network namespaces";
  if (!NamespacePair::Ip({"netns", "list"})) GTEST_SKIP() << "iproute2 'ip netns' unavailable";
  NamespacePair ns;
  // Creating namespaces and veth pairs needs kernel support this environment may not give (e.g. some
  // containers); that is not a failure of the profile under test.
  if (!ns.ok()) GTEST_SKIP() << "could not set up network namespaces with a veth pair here";
  const std::string d = std::to_string(ralc::testing::TestDomain());
  const long before = ns.RxPackets();
  ASSERT_GE(before, 0);

  launch::RunResult listener, talker;
  std::thread lt([&] {
    listener = RunInNamespace(
        ns.a(), {Bin("ralc_demo_listener"), "--domain", d, "--set", "expect=20", "--max-runtime", "40"}, 60);
  });
  std::thread tt([&] {
    talker = RunInNamespace(
        ns.a(),
        {Bin("ralc_demo_talker"), "--domain", d, "--set", "samples=20", "--set", "rate_hz=20", "--max-runtime", "40"},
        60);
  });
  lt.join();
  tt.join();
  ASSERT_EQ(listener.status.code, 0) << listener.output;
  ASSERT_EQ(talker.status.code, 0) << talker.output;
  EXPECT_NE(listener.output.find("received 20/20 intact"), std::string::npos);
  const long after = ns.RxPackets();
  std::cout << "veth peer received " << after - before << " packet(s) during the localhost-only run\n";
  EXPECT_EQ(after, before) << "the localhost-only profile sent packets out of a non-loopback interface";

  // Control: the same component with UDP allowed on every interface reaches the veth.
  ralc::testing::TempDir dir;
  std::ifstream in(ralc::testing::SourcePath("deploy/profiles/localhost.xml"));
  std::stringstream ss;
  ss << in.rdbuf();
  std::string xml = std::regex_replace(ss.str(), std::regex("<interfaceWhiteList>[\\s\\S]*?</interfaceWhiteList>"), "");
  xml = std::regex_replace(xml, std::regex("<initialPeersList>[\\s\\S]*?</initialPeersList>"), "");
  const auto open_profile = dir.Write("open.xml", xml);
  const long before_control = ns.RxPackets();
  const auto control = RunInNamespace(
      ns.a(),
      {Bin("ralc_demo_talker"), "--domain", d, "--profile", open_profile, "--set", "samples=0", "--max-runtime", "1.5"},
      30);
  EXPECT_EQ(control.status.code, 0) << control.output;
  const long after_control = ns.RxPackets();
  std::cout << "veth peer received " << after_control - before_control
            << " packet(s) during the open-profile control run\n";
  EXPECT_GT(after_control, before_control) << "control run sent nothing: the probe would not see a leak";
}

}  // namespace
}  // namespace ralc
