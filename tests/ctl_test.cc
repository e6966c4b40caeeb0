// `ralc ctl` and `ralc teleop` against a running exploration (the home, free running at 2x): pause holds
// the robot still, goto and dock drive it and wait there, the e-stop latches (goto, resume and teleop are
// refused, nothing moves) until cleared, teleop turns the robot from piped keys, resume goes on exploring.
// The robot's motion is read from the simulator's ground truth (sim/ground_truth).

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <thread>

#include "components/launch/core/process.h"
#include "tests/support/harness.h"

namespace ralc {
namespace {

using namespace std::chrono_literals;
using ralc::testing::Bin;
using ralc::testing::OutputWatcher;

struct Pose {
  double x = 0, y = 0, yaw = 0;
};

double AngleDiff(double a, double b) { return std::abs(std::remainder(a - b, 2 * M_PI)); }

class RobotControl : public ::testing::Test {
 protected:
  std::string d = std::to_string(ralc::testing::TestDomain(0));

  launch::RunResult Ctl(std::vector<std::string> args, double timeout_s = 40) {
    args.insert(args.begin(), "ctl");
    args.push_back("--domain");
    args.push_back(d);
    return ralc::testing::Run(Bin("ralc"), args, timeout_s);
  }

  // A Pose2D field of a topic's next message (`ralc topic echo --field`).
  Pose Echo(const std::string& topic, const std::string& field) {
    const auto r = ralc::testing::Run(
        Bin("ralc"), {"topic", "echo", topic, "--once", "--json", "--field", field, "--domain", d}, 30);
    const auto j = nlohmann::json::parse(r.stdout_text, nullptr, false);
    EXPECT_TRUE(j.is_object()) << r.output;
    if (!j.is_object()) return {};
    return {j["x"].get<double>(), j["y"].get<double>(), j["yaw"].get<double>()};
  }
  Pose GroundTruth() { return Echo("sim/ground_truth", "pose"); }
  // The robot's pose by odometry (its frame is the map's at the start; 30 s in, they differ by centimetres).
  Pose Odometry() { return Echo("slam/odometry", "pose.pose"); }

  // Whether the robot moves (position or heading) over `wall` seconds.
  bool Moves(std::chrono::milliseconds wall, double tol_m = 0.02, double tol_rad = 0.03) {
    const Pose a = GroundTruth();
    std::this_thread::sleep_for(wall);
    const Pose b = GroundTruth();
    return std::hypot(a.x - b.x, a.y - b.y) > tol_m || AngleDiff(a.yaw, b.yaw) > tol_rad;
  }

  // Whether it moves within 10 s (an exploring robot stands now and then: a goal reached, a new one coming).
  bool MovesSoon() {
    for (int i = 0; i < 5; ++i) {
      if (Moves(2s)) return true;
    }
    return false;
  }
};

TEST_F(RobotControl, PauseGotoDockEstopTeleopAndResumeAgainstARunningExploration) {
  const auto shm_before = ralc::testing::ShmFiles();
  ralc::testing::TempDir dir;
  std::string explore_tail;  // how the exploration ended
  // Nothing running yet: a clear error, exit 1.
  const auto none = Ctl({"pause", "--wait", "2"});
  EXPECT_EQ(none.status.code, 1) << none.output;
  EXPECT_NE(none.output.find("nothing reads control/command on domain " + d), std::string::npos) << none.output;
  {
    launch::ChildProcess explore({Bin("ralc"),
                                  {"explore", "--plan", "home", "--method", "frontier", "--rtf", "2", "--timeout",
                                   "900", "--domain", d, "--out", dir.path() + "/run"},
                                  {}});
    OutputWatcher out(explore);
    ASSERT_FALSE(out.WaitFor(R"(\[explore\] sim +([0-9.]+) s)", 120s).empty()) << out.Text();
    const Pose start = GroundTruth();
    // 30 s of exploration: the robot has left the dock.
    for (;;) {
      const auto m = out.WaitFor(R"(\[explore\] sim +([0-9.]+) s)", 60s);
      ASSERT_FALSE(m.empty()) << out.Text();
      if (std::stod(m[1]) >= 30) break;
    }
    ASSERT_TRUE(MovesSoon()) << "the robot should be exploring";

    // pause: the robot stands.
    const auto pause = Ctl({"pause"});
    EXPECT_EQ(pause.status.code, 0) << pause.output;
    EXPECT_NE(pause.stdout_text.find("paused by ralc ctl@"), std::string::npos) << pause.output;
    std::this_thread::sleep_for(1s);
    EXPECT_FALSE(Moves(3s)) << "paused, the robot should stand";
    const auto status = Ctl({"status"});
    EXPECT_EQ(status.status.code, 0) << status.output;
    EXPECT_NE(status.stdout_text.find("explorer:  control paused"), std::string::npos) << status.output;
    EXPECT_NE(status.stdout_text.find("navigator: e-stop off"), std::string::npos) << status.output;

    // dock: driven back to where the exploration began, paused there.
    const Pose before_dock = GroundTruth();
    const Pose paused_at = Odometry();
    const auto dock = Ctl({"dock", "--wait-done", "--timeout", "120"}, 150);
    EXPECT_EQ(dock.status.code, 0) << dock.output;
    EXPECT_NE(dock.stdout_text.find("docking by ralc ctl@"), std::string::npos) << dock.output;
    EXPECT_NE(dock.stdout_text.find("; reached"), std::string::npos) << dock.output;
    const Pose at_dock = GroundTruth();
    EXPECT_LT(std::hypot(at_dock.x - start.x, at_dock.y - start.y), 0.5) << "the dock is where it began";
    EXPECT_GT(std::hypot(at_dock.x - before_dock.x, at_dock.y - before_dock.y), 0.3) << "it had to drive there";
    EXPECT_FALSE(Moves(2s)) << "at the dock, paused";

    // goto: to where the robot was paused, and back there.
    const auto go =
        Ctl({"goto", std::to_string(paused_at.x), std::to_string(paused_at.y), "--wait-done", "--timeout", "120"}, 150);
    EXPECT_EQ(go.status.code, 0) << go.output;
    EXPECT_NE(go.stdout_text.find("; reached"), std::string::npos) << go.output;
    const Pose there = GroundTruth();
    EXPECT_LT(std::hypot(there.x - before_dock.x, there.y - before_dock.y), 0.5) << "back where it was paused";

    // e-stop: latched; goto, resume and teleop refused; nothing moves.
    const auto estop = Ctl({"estop"});
    EXPECT_EQ(estop.status.code, 0) << estop.output;
    EXPECT_NE(estop.stdout_text.find("navigator: e-stop latched ("), std::string::npos) << estop.output;
    const auto refused_goto = Ctl({"goto", "0", "0"});
    EXPECT_EQ(refused_goto.status.code, 1) << refused_goto.output;
    EXPECT_NE(refused_goto.stdout_text.find("refused: the e-stop is latched"), std::string::npos)
        << refused_goto.output;
    EXPECT_EQ(Ctl({"resume"}).status.code, 1);
    const auto teleop_stopped = ralc::testing::Run(
        "/bin/sh",
        {"-c", "(sleep 1; printf a; sleep 2; printf s; sleep 0.3) | '" + Bin("ralc") + "' teleop --domain " + d}, 30);
    EXPECT_EQ(teleop_stopped.status.code, 0) << teleop_stopped.output;
    EXPECT_FALSE(Moves(1s)) << "e-stopped, teleop must not move the robot";
    const auto status2 = Ctl({"status"});
    EXPECT_NE(status2.stdout_text.find("e-stop LATCHED"), std::string::npos) << status2.output;

    // Cleared: still paused (resume is explicit).
    const auto clear = Ctl({"estop", "--clear"});
    EXPECT_EQ(clear.status.code, 0) << clear.output;
    EXPECT_NE(clear.stdout_text.find("e-stop cleared"), std::string::npos) << clear.output;
    EXPECT_FALSE(Moves(2s)) << "after the clear the exploration stays paused";

    // teleop from piped keys: turn left on the spot for 1.5 s (3 s of sim time), then stop. The first key
    // waits 3 s: the new tool must have discovered the explorer and the navigator (UDP only) first; with
    // 1 s, a loaded CI run once turned nothing (the tool had heard no exploration/state yet).
    const Pose before_turn = GroundTruth();
    const auto teleop = ralc::testing::Run(
        "/bin/sh",
        {"-c", "(sleep 3; printf a; sleep 1.5; printf s; sleep 0.5) | '" + Bin("ralc") + "' teleop --domain " + d}, 30);
    EXPECT_EQ(teleop.status.code, 0) << teleop.output;
    EXPECT_NE(teleop.output.find("explorer: teleop | navigator: teleop"), std::string::npos) << teleop.output;
    EXPECT_NE(teleop.output.find("the explorer stays paused"), std::string::npos) << teleop.output;
    const Pose after_turn = GroundTruth();
    EXPECT_GT(AngleDiff(after_turn.yaw, before_turn.yaw), 0.5) << "teleop should have turned the robot";
    EXPECT_LT(std::hypot(after_turn.x - before_turn.x, after_turn.y - before_turn.y), 0.1) << "on the spot";
    EXPECT_FALSE(Moves(1500ms)) << "after teleop, paused";

    // resume: exploring again.
    const auto resume = Ctl({"resume"});
    EXPECT_EQ(resume.status.code, 0) << resume.output;
    EXPECT_NE(resume.stdout_text.find("resumed by ralc ctl@"), std::string::npos) << resume.output;
    EXPECT_TRUE(MovesSoon()) << "resumed, the robot should explore again";

    explore.Signal(SIGINT);
    out.Drain(60s);
    const auto ended = explore.Wait(30);
    ASSERT_TRUE(ended.has_value());
    const auto lines = ralc::testing::Lines(out.Text());
    std::string tail;
    for (std::size_t i = lines.size() > 15 ? lines.size() - 15 : 0; i < lines.size(); ++i) tail += lines[i] + "\n";
    explore_tail = tail + "(" + ended->ToString() + ")";
    if (HasFailure()) {
      // What the explorer and the navigator did with the commands.
      std::string log;
      for (const auto& line : ralc::testing::Lines(ralc::testing::ReadFile(dir.path() + "/run/explore.log"))) {
        if (line.find("control") != std::string::npos || line.find("e-stop") != std::string::npos ||
            line.find("teleop") != std::string::npos) {
          log += line + "\n";
        }
      }
      ADD_FAILURE() << "explore.log:\n" << log;
    }
  }
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, ralc::testing::TestDomain(0)), std::vector<std::string>{})
      << explore_tail;
}

}  // namespace
}  // namespace ralc
