#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "components/common/runtime/node_context.h"

namespace ralc::runtime {
namespace {

using namespace std::chrono_literals;

bool WaitUntil(const std::function<bool()>& pred, std::chrono::milliseconds timeout = 5s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pred()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

TEST(TimerService, SimTimeTimerFiresOncePerSimulatedPeriod) {
  common::ManualClock sim(0);
  auto strand = std::make_shared<dds::Strand>();
  TimerService timers(sim, strand);
  std::atomic<int> fired{0};
  timers.Add(
      1.0, [&] { ++fired; }, common::TimerClock::kComponent);
  std::this_thread::sleep_for(30ms);
  EXPECT_EQ(fired.load(), 0) << "sim time did not move";
  sim.Set(common::SecondsToNs(2.5));
  timers.Notify();
  EXPECT_TRUE(WaitUntil([&] { return fired.load() == 2; }));
  sim.Set(common::SecondsToNs(3.0));
  timers.Notify();
  EXPECT_TRUE(WaitUntil([&] { return fired.load() == 3; }));
  timers.Stop();
}

TEST(TimerService, WallTimerRunsUnderTheStrandAndStops) {
  common::WallClock wall;
  auto strand = std::make_shared<dds::Strand>();
  TimerService timers(wall, strand);
  std::atomic<int> fired{0};
  const auto id = timers.Add(
      0.01, [&] { ++fired; }, common::TimerClock::kWall);
  EXPECT_TRUE(WaitUntil([&] { return fired.load() >= 3; }));
  timers.Remove(id);
  const int after_remove = fired;
  std::this_thread::sleep_for(50ms);
  EXPECT_LE(fired.load(), after_remove + 1);
  strand->Close();
  timers.Add(
      0.01, [&] { ++fired; }, common::TimerClock::kWall);
  const int closed = fired;
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(fired.load(), closed) << "a closed strand runs nothing";
  timers.Stop();
  EXPECT_THROW(timers.Add(
                   0.0, [] {}, common::TimerClock::kWall),
               std::invalid_argument);
}

}  // namespace
}  // namespace ralc::runtime
