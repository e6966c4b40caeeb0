#include "sim_bridge/core/simulator.h"

#include <gtest/gtest.h>

#include <cstring>

#include "components/common/core/errors.h"
#include "sim_bridge/test/test_plans.h"

namespace ralc::sim {
namespace {

using testing::MakeRoom;

// A scripted drive: straight, turn, straight, as fixed commands per tick.
void Script(Simulator& sim, int tick) {
  const int phase = (tick / 40) % 3;
  sim.Command(phase == 1 ? 0.05 : 0.3, phase == 1 ? 0.8 : 0.1);
}

struct Recording {
  std::string ground_truth;  // raw bytes of every pose
  std::string depth;         // raw bytes of every range
  std::size_t imu = 0, wheels = 0, depth_scans = 0, features = 0, gt = 0;
};

Recording RunScripted(std::int64_t seed, int ticks) {
  SimOptions o;
  o.seed = seed;
  Simulator sim(MakeRoom(8, 6), o);
  Recording r;
  for (int t = 0; t < ticks; ++t) {
    Script(sim, t);
    const TickOutput out = sim.Tick();
    for (const auto& g : out.ground_truth)
      r.ground_truth.append(reinterpret_cast<const char*>(&g.pose), sizeof(g.pose));
    for (const auto& d : out.depth) {
      r.depth.append(reinterpret_cast<const char*>(d.ranges.data()), d.ranges.size() * sizeof(float));
    }
    r.imu += out.imu.size();
    r.wheels += out.wheels.size();
    r.depth_scans += out.depth.size();
    r.features += out.features.size();
    r.gt += out.ground_truth.size();
  }
  return r;
}

TEST(Simulator, SameSeedSameCommandsGiveByteIdenticalRuns) {
  const Recording a = RunScripted(42, 400), b = RunScripted(42, 400);
  ASSERT_FALSE(a.ground_truth.empty());
  EXPECT_TRUE(a.ground_truth == b.ground_truth);
  EXPECT_TRUE(a.depth == b.depth);
  // Another seed changes the noise, not the motion (commands do not depend on sensors here).
  const Recording c = RunScripted(43, 400);
  EXPECT_TRUE(a.ground_truth == c.ground_truth);
  EXPECT_FALSE(a.depth == c.depth);
}

TEST(Simulator, SensorsRunAtTheirRates) {
  const Recording r = RunScripted(1, 200);  // 10 s of sim time
  EXPECT_EQ(r.imu, 1000u);
  EXPECT_EQ(r.wheels, 500u);
  EXPECT_EQ(r.depth_scans, 100u);
  EXPECT_EQ(r.features, 100u);
  EXPECT_EQ(r.gt, 500u);
}

TEST(Simulator, StampsAreTheSimulatedTimeAndMonotonic) {
  Simulator sim(MakeRoom(4, 4), SimOptions{});
  common::TimeNs last_imu = 0;
  for (int t = 0; t < 20; ++t) {
    const auto out = sim.Tick();
    EXPECT_EQ(out.sim_time_ns, (t + 1) * 50'000'000LL);
    for (const auto& i : out.imu) {
      EXPECT_EQ(i.stamp_ns, last_imu + 10'000'000LL);
      last_imu = i.stamp_ns;
    }
  }
  EXPECT_EQ(sim.tick(), 20u);
}

// A resumed run's clock (start_time_s) shifts every stamp and nothing else: the same motion, the same
// readings, the same rates.
TEST(Simulator, StartTimeShiftsTheStampsOnly) {
  SimOptions late;
  late.start_time_s = 61.0;
  Simulator a(MakeRoom(8, 6), SimOptions{}), b(MakeRoom(8, 6), late);
  EXPECT_EQ(b.now_ns(), 61'000'000'000LL);
  EXPECT_EQ(b.start_ns(), 61'000'000'000LL);
  std::size_t readings = 0;
  for (int t = 0; t < 100; ++t) {
    Script(a, t);
    Script(b, t);
    const TickOutput x = a.Tick(), y = b.Tick();
    ASSERT_EQ(y.sim_time_ns, x.sim_time_ns + 61'000'000'000LL);
    ASSERT_EQ(x.imu.size(), y.imu.size());
    ASSERT_EQ(x.depth.size(), y.depth.size());
    ASSERT_EQ(x.ground_truth.size(), y.ground_truth.size());
    for (std::size_t i = 0; i < x.ground_truth.size(); ++i) {
      EXPECT_EQ(y.ground_truth[i].stamp_ns, x.ground_truth[i].stamp_ns + 61'000'000'000LL);
      EXPECT_EQ(std::memcmp(&x.ground_truth[i].pose, &y.ground_truth[i].pose, sizeof(Pose2)), 0);
    }
    for (std::size_t i = 0; i < x.depth.size(); ++i) {
      EXPECT_EQ(y.depth[i].stamp_ns, x.depth[i].stamp_ns + 61'000'000'000LL);
      ASSERT_EQ(x.depth[i].ranges.size(), y.depth[i].ranges.size());  // byte for byte: a dropout is NaN
      EXPECT_EQ(std::memcmp(x.depth[i].ranges.data(), y.depth[i].ranges.data(), x.depth[i].ranges.size() * 4), 0);
      ++readings;
    }
  }
  EXPECT_EQ(readings, 50u);  // 5 s at 10 Hz
}

TEST(Simulator, RobotStopsWhenCommandsStop) {
  Simulator sim(MakeRoom(10, 4), SimOptions{});
  const double x0 = sim.world().RobotPose().x;
  sim.Command(0.3, 0);
  for (int t = 0; t < 40; ++t) sim.Tick();  // 2 s, one command only
  EXPECT_NEAR(sim.world().LinearSpeed(), 0.0, 1e-6);
  // Moved for 0.5 s (timeout) plus the ramps: between 0.1 and 0.2 m.
  const double moved = sim.world().RobotPose().x - x0;
  EXPECT_GT(moved, 0.1);
  EXPECT_LT(moved, 0.2);
}

TEST(Simulator, OptionsAreChecked) {
  EXPECT_THROW(SimOptions::Schema().Load(YAML::Load("imu: {rate_hz: 500}"), "sim.yaml"), common::InputError);
  EXPECT_THROW(SimOptions::Schema().Load(YAML::Load("dock: [1, 2]"), "sim.yaml"), common::InputError);
  EXPECT_THROW(SimOptions::Schema().Load(YAML::Load("depth: {min_range_m: 5}"), "sim.yaml"), common::InputError);
  EXPECT_NO_THROW(SimOptions::Schema().Load(YAML::Load("substeps: 10\nimu: {rate_hz: 200}"), "sim.yaml"));
  SimOptions o;
  o.dock = {0.0, 0.0, 0.0};  // in the wall
  EXPECT_THROW(Simulator(MakeRoom(4, 4), o), common::InputError);
}

}  // namespace
}  // namespace ralc::sim
