// `ralc explore` end to end: every component its own process in lockstep, on a small plan of two rooms
// and a door (the built-in two_rooms): the exploration finishes back at the dock, covers the plan,
// nothing collides, no false loop closure, the map matches the run's reference (mIoU >= 0.8); and the run
// leaves what the README promises (map for Nav2, picture, metrics, the stack to repeat it).
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "tests/support/harness.h"

namespace ralc {
namespace {

using ralc::testing::Bin;
using ralc::testing::SourcePath;
using ralc::testing::TempDir;
using ralc::testing::TestDomain;

TEST(Explore, TwoRoomsEndToEndAsProcesses) {
  TempDir dir;
  const auto shm_before = ralc::testing::ShmFiles();
  const std::string out = dir.path() + "/run";
  const auto r =
      ralc::testing::Run(Bin("ralc"),
                         {"explore", "--plan", "two_rooms", "--method", "frontier", "--seed", "1", "--lockstep",
                          "--timeout", "600", "--out", out, "--domain", std::to_string(TestDomain(0))},
                         240);
  std::printf("%s", r.output.c_str());
  ASSERT_EQ(r.status.code, 0) << r.output;
  for (const char* f : {"metrics.json", "map.pgm", "map.yaml", "map.png", "stack.yaml", "explore.log",
                        "ground_truth.csv", "keyframes.csv", "reference/map.yaml"}) {
    EXPECT_TRUE(std::filesystem::exists(out + "/" + f)) << f;
  }
  const auto m = nlohmann::json::parse(ralc::testing::ReadFile(out + "/metrics.json"));
  for (const char* key : {"duration_s", "wall_s", "path_length_m", "keyframes_created", "keyframes_final", "submaps",
                          "pgo_time_mean_ms", "pgo_runs", "loop_closures", "false_closures", "miou", "mdte_m", "ate_m",
                          "ate_odom_m", "coverage", "collisions", "regions_completed", "finished", "reason"}) {
    ASSERT_TRUE(m.contains(key)) << key << " missing:\n" << m.dump(1);
  }
  // Lockstep makes the run one run (docs/lockstep.md): seed 1 finishes back at the dock in about 90 s of
  // sim time with no collision, covering 99%, mIoU 0.89.
  EXPECT_TRUE(m["finished"].get<bool>()) << m["reason"];
  EXPECT_TRUE(m["returned_to_dock"].get<bool>());
  EXPECT_GE(m["coverage"].get<double>(), 0.95);
  EXPECT_EQ(m["collisions"].get<int>(), 0);
  EXPECT_EQ(m["false_closures"].get<double>(), 0);
  EXPECT_LE(m["duration_s"].get<double>(), 600.5);
  EXPECT_GE(m["miou"].get<double>(), 0.8) << "the map against the reference (the same submaps at the true poses)";
  std::printf("finished %d (%s), coverage %.3f, mIoU %.3f, collisions %d, ATE %.3f vs odometry %.3f\n",
              m["finished"].get<bool>() ? 1 : 0, m["reason"].get<std::string>().c_str(), m["coverage"].get<double>(),
              m["miou"].get<double>(), m["collisions"].get<int>(), m["ate_m"].get<double>(),
              m["ate_odom_m"].get<double>());
  // Progress was printed live and the summary at the end.
  EXPECT_NE(r.output.find("[explore] sim"), std::string::npos);
  EXPECT_NE(r.output.find("coverage"), std::string::npos);
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, TestDomain(0)), std::vector<std::string>{});
}

TEST(Explore, TwoRoomsComposedInOneProcess) {
  // The same nodes as nodes of one ralc_container process (--composed): the same acceptance, and the
  // composed.yaml that runs it.
  TempDir dir;
  const auto shm_before = ralc::testing::ShmFiles();
  const std::string out = dir.path() + "/run";
  const auto r =
      ralc::testing::Run(Bin("ralc"),
                         {"explore", "--plan", "two_rooms", "--method", "frontier", "--seed", "1", "--lockstep",
                          "--composed", "--timeout", "600", "--out", out, "--domain", std::to_string(TestDomain(2))},
                         240);
  std::printf("%s", r.output.c_str());
  ASSERT_EQ(r.status.code, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(out + "/composed.yaml"));
  const auto m = nlohmann::json::parse(ralc::testing::ReadFile(out + "/metrics.json"));
  EXPECT_TRUE(m["composed"].get<bool>());
  EXPECT_TRUE(m["finished"].get<bool>()) << m["reason"];
  EXPECT_GE(m["coverage"].get<double>(), 0.95);
  EXPECT_EQ(m["collisions"].get<int>(), 0);
  EXPECT_EQ(m["false_closures"].get<double>(), 0);
  EXPECT_GE(m["miou"].get<double>(), 0.8);
  // One process: the launcher started one.
  const std::string log = ralc::testing::ReadFile(out + "/explore.log");
  EXPECT_NE(log.find("nodes composed"), std::string::npos);
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, TestDomain(2)), std::vector<std::string>{});
}

TEST(Explore, ComposedAndSeparateProcessesAreOneRunOfTheHome) {
  // Lockstep makes a run depend on nothing but plan, seed and code (docs/lockstep.md): the first 40 s of
  // the home as separate processes and as one composed process hand every component the same messages
  // at the same ticks (their lockstep traces are equal line by line, payload digests included) and move
  // the robot the same way. Both used to part at the explorer's first goal (t = 2-3 s), whose first
  // message could reach a faster receiver a tick early.
  TempDir dir;
  std::map<std::string, std::string> traces;
  for (const bool composed : {false, true}) {
    const std::string run = dir.path() + (composed ? "/composed" : "/processes");
    std::filesystem::create_directories(run + "/trace");
    std::vector<std::string> args = {
        "explore",    "--plan",    "home", "--method", "frontier",   "--seed",   "1",
        "--lockstep", "--timeout", "40",   "--out",    run + "/out", "--domain", std::to_string(TestDomain(0))};
    if (composed) args.push_back("--composed");
    const auto r = ralc::testing::Run(Bin("ralc"), args, 120, {{"RALC_LOCKSTEP_TRACE", run + "/trace"}});
    ASSERT_TRUE(std::filesystem::exists(run + "/out/ground_truth.csv")) << r.output;
    traces[run] = ralc::testing::ReadFile(run + "/out/ground_truth.csv");
  }
  const std::string a = dir.path() + "/processes", b = dir.path() + "/composed";
  EXPECT_GT(std::count(traces[a].begin(), traces[a].end(), '\n'), 700) << "40 s of ground truth at 20 Hz";
  EXPECT_TRUE(traces[a] == traces[b]) << "the robot moved differently";
  int compared = 0;
  for (const auto& e : std::filesystem::directory_iterator(a + "/trace")) {
    const std::string name = e.path().filename().string();
    const std::string ta = ralc::testing::ReadFile(e.path().string());
    const std::string tb = ralc::testing::ReadFile(b + "/trace/" + name);
    if (ta == tb) {
      ++compared;
      continue;
    }
    std::size_t i = 0;
    while (i < ta.size() && i < tb.size() && ta[i] == tb[i]) ++i;
    const std::size_t line = ta.rfind('\n', i) == std::string::npos ? 0 : ta.rfind('\n', i) + 1;
    ADD_FAILURE() << name << " parts at: " << ta.substr(line, ta.find('\n', line) - line) << " | "
                  << tb.substr(line, tb.find('\n', line) - line);
  }
  EXPECT_GE(compared, 7) << "a trace per lockstep component";
  EXPECT_NE(ralc::testing::ReadFile(a + "/trace/navigator.trace").find("deliver exploration/goal"), std::string::npos)
      << "the explorer sent goals within the 40 s";
}

TEST(Explore, RefusesWhatItCannotDo) {
  TempDir dir;
  const auto method = ralc::testing::Run(
      Bin("ralc"),
      {"explore", "--method", "magic", "--out", dir.path() + "/x", "--domain", std::to_string(TestDomain(1))}, 30);
  EXPECT_EQ(method.status.code, 2) << method.output;
  EXPECT_NE(method.output.find("--method"), std::string::npos) << method.output;
  const auto plan = ralc::testing::Run(
      Bin("ralc"),
      {"explore", "--plan", "castle", "--out", dir.path() + "/x", "--domain", std::to_string(TestDomain(1))}, 30);
  EXPECT_EQ(plan.status.code, 2) << plan.output;
  EXPECT_NE(plan.output.find("not a built-in plan"), std::string::npos) << plan.output;
  const auto timeout = ralc::testing::Run(
      Bin("ralc"),
      {"explore", "--timeout", "-5", "--out", dir.path() + "/x", "--domain", std::to_string(TestDomain(1))}, 30);
  EXPECT_EQ(timeout.status.code, 2) << timeout.output;
  EXPECT_NE(timeout.output.find("--timeout"), std::string::npos) << timeout.output;
  // Without --method the stack is ALCv2 mode's: an override of a process it lacks names the method.
  const auto set = ralc::testing::Run(
      Bin("ralc"),
      {"explore", "--set", "nothing.x=1", "--out", dir.path() + "/x", "--domain", std::to_string(TestDomain(1))}, 30);
  EXPECT_EQ(set.status.code, 2) << set.output;
  EXPECT_NE(set.output.find("no process 'nothing' in a alcv2 run"), std::string::npos) << set.output;
}

TEST(Explore, RefusesADomainAnotherStackIsRunningOn) {
  // Two stacks on one domain would mix their sensors and goals (a run on a busy domain gave an ATE of
  // 6.9 m): a process sending heartbeats there, and explore stops before starting anything.
  const int domain = TestDomain(3);
  launch::ChildProcess other(
      {Bin("ralc_demo_listener"), {"--domain", std::to_string(domain), "--set", "expect=0"}, {}});
  ralc::testing::OutputWatcher out(other);
  ASSERT_FALSE(out.WaitFor("active \\(domain", std::chrono::seconds(20)).empty()) << out.Text();
  TempDir dir;
  const auto busy =
      ralc::testing::Run(Bin("ralc"), {"explore", "--out", dir.path() + "/x", "--domain", std::to_string(domain)}, 60);
  other.Signal(SIGTERM);
  ASSERT_TRUE(other.Wait(10.0).has_value());
  EXPECT_EQ(busy.status.code, 2) << busy.output;
  EXPECT_NE(busy.output.find("DDS domain " + std::to_string(domain) + " is in use"), std::string::npos) << busy.output;
  EXPECT_NE(busy.output.find("(pid " + std::to_string(other.pid()) + ")"), std::string::npos) << busy.output;
  EXPECT_FALSE(std::filesystem::exists(dir.path() + "/x/metrics.json"));
}

}  // namespace
}  // namespace ralc
