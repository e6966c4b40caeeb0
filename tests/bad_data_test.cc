// Bad DDS data (#12): while a stack explores (two_rooms, R-ALC, free running at 2x), a stranger on the
// domain publishes garbage on every ralc topic for 15 s: well-formed samples of each topic's type filled
// with hostile values (IdlRegistry::Garbage: NaN, infinities, limits, enums past their end, random sizes
// and bytes) and payloads that do not deserialize at all. No component may crash or be restarted, every
// one counts what it refused in its heartbeat, and the exploration goes on afterwards.

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "components/launch/core/process.h"
#include "tests/support/harness.h"

namespace ralc {
namespace {

using namespace std::chrono_literals;
using ralc::testing::Bin;
using ralc::testing::OutputWatcher;

// One component as `ralc node list --json` reports it.
struct Beat {
  std::uint32_t pid = 0;
  std::string state;
  int restarts = 0;
  std::uint64_t rejected = 0;
  std::string last_rejected;
};

std::map<std::string, Beat> NodeList(const std::string& domain) {
  const auto r = ralc::testing::Run(Bin("ralc"), {"node", "list", "--json", "--domain", domain}, 30);
  std::map<std::string, Beat> out;
  const auto j = nlohmann::json::parse(r.stdout_text, nullptr, false);
  if (!j.is_array()) return out;
  for (const auto& n : j) {
    Beat b;
    b.pid = n["pid"].get<std::uint32_t>();
    b.state = n["state"].get<std::string>();
    b.restarts = n["restarts"].get<int>();
    b.rejected = n["rejected"].get<std::uint64_t>();
    b.last_rejected = n["last_rejected"].get<std::string>();
    out[n["name"].get<std::string>()] = b;
  }
  return out;
}

TEST(BadData, GarbageOnEveryTopicIsRefusedCountedAndSurvived) {
  const auto shm_before = ralc::testing::ShmFiles();
  const int domain = ralc::testing::TestDomain(0);
  const std::string d = std::to_string(domain);
  ralc::testing::TempDir dir;
  std::string report;
  {
    launch::ChildProcess explore({Bin("ralc"),
                                  {"explore", "--plan", "two_rooms", "--method", "ralc", "--rtf", "2", "--timeout",
                                   "900", "--domain", d, "--out", dir.path() + "/run"},
                                  {}});
    OutputWatcher out(explore);
    auto sim_time_at_least = [&](double s, std::chrono::seconds timeout) {
      const auto deadline = std::chrono::steady_clock::now() + timeout;
      while (std::chrono::steady_clock::now() < deadline) {
        const auto m = out.WaitFor(R"(\[explore\] sim +([0-9.]+) s)", 60s);
        if (m.empty()) return -1.0;
        if (std::stod(m[1]) >= s) return std::stod(m[1]);
      }
      return -1.0;
    };
    ASSERT_GE(sim_time_at_least(15, 180s), 0) << out.Text();

    // The stack's components (their heartbeats, through `ralc node list`).
    std::map<std::string, Beat> before;
    for (int i = 0; i < 10 && before.size() < 12; ++i) before = NodeList(d);
    std::set<std::string> names;
    std::string listed;
    for (const auto& [name, b] : before) {
      names.insert(name);
      listed += " " + name;
    }
    ASSERT_GE(names.size(), 12u) << "the R-ALC stack has twelve components; heard from:" << listed;

    // 15 s of garbage from a stranger, about 5 samples a second on each topic.
    const auto stranger = ralc::testing::Run(Bin("tests/bad_data_publisher"), {d, "15", "12"}, 60);
    ASSERT_TRUE(stranger.status.success()) << stranger.output;
    const std::string sent = stranger.stdout_text;

    // Right after: every component alive (the same pid: no crash, no restart), active, and each has
    // refused garbage.
    std::this_thread::sleep_for(2s);
    // Asked again while someone is missing: one `ralc node list` may come back short (once in a loaded
    // CI run it listed nobody); a dead component stays missing and fails below.
    std::map<std::string, Beat> after;
    for (int i = 0; i < 5; ++i) {
      after = NodeList(d);
      bool all = true;
      for (const auto& name : names) all = all && after.count(name) != 0;
      if (all) break;
    }
    std::uint64_t total = 0;
    for (const auto& name : names) {
      SCOPED_TRACE(name);
      EXPECT_EQ(after.count(name), 1u) << "no heartbeat: the component is gone";
      if (after.count(name) == 0) continue;
      const Beat& b = after.at(name);
      report += name + ": " + std::to_string(b.rejected) + " refused (last: " + b.last_rejected + ")\n";
      total += b.rejected;
      EXPECT_EQ(b.pid, before.at(name).pid) << "restarted: the component died or hung";
      EXPECT_EQ(b.restarts, 0);
      EXPECT_EQ(b.state, "active");
      EXPECT_GT(b.rejected, 0u) << "every component subscribes to something that got garbage";
    }
    std::printf("garbage: %s%llu refused in all\n%s", sent.c_str(), static_cast<unsigned long long>(total),
                report.c_str());

    // The exploration goes on: 10 s more of sim time.
    const double after_garbage = sim_time_at_least(0, 60s);
    ASSERT_GE(after_garbage, 0) << "the exploration's progress stopped being printed\n" << out.Text();
    EXPECT_GE(sim_time_at_least(after_garbage + 10, 60s), 0) << out.Text();
    explore.Signal(SIGINT);
    out.Drain(60s);
    const auto ended = explore.Wait(30);
    ASSERT_TRUE(ended.has_value());
    if (HasFailure()) {
      std::string log;
      for (const auto& line : ralc::testing::Lines(ralc::testing::ReadFile(dir.path() + "/run/explore.log"))) {
        if (line.find("->") != std::string::npos || line.find("stopp") != std::string::npos ||
            line.find("failed") != std::string::npos || line.find("[launch]") != std::string::npos) {
          log += line + "\n";
        }
      }
      ADD_FAILURE() << "explore.log (transitions, stops, failures):\n" << log << "\n(" << ended->ToString() << ")";
    }
  }
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, domain), std::vector<std::string>{}) << report;
}

}  // namespace
}  // namespace ralc
