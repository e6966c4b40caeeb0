#include <gtest/gtest.h>

#include <thread>

#include "components/common/core/clock.h"
#include "components/common/core/timer_queue.h"

namespace ralc::common {
namespace {

TEST(ManualClock, OnlyMovesForward) {
  ManualClock c(100);
  EXPECT_TRUE(c.IsSimulated());
  EXPECT_EQ(c.Now(), 100);
  EXPECT_TRUE(c.Set(200));
  EXPECT_FALSE(c.Set(150));
  EXPECT_EQ(c.Now(), 200);
}

TEST(ManualClock, WaitUntilWakesWhenSet) {
  ManualClock c(0);
  std::thread t([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    c.Set(5 * kNsPerSecond);
  });
  EXPECT_TRUE(c.WaitUntil(5 * kNsPerSecond, std::chrono::seconds(5)));
  t.join();
  EXPECT_FALSE(c.WaitUntil(6 * kNsPerSecond, std::chrono::milliseconds(10)));
}

TEST(WallClocks, AdvanceAndAreNotSimulated) {
  WallClock w;
  MonotonicClock m;
  EXPECT_FALSE(w.IsSimulated());
  EXPECT_GT(w.Now(), 1'600'000'000LL * kNsPerSecond);  // after 2020
  const TimeNs a = m.Now();
  std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_GE(m.Now() - a, 2'000'000);
}

TEST(TimerQueue, FiresAtPeriodAndSkipsMissedWallPeriods) {
  TimerQueue q;
  const auto id = q.Add(100, 100, TimerClock::kWall, /*catch_up=*/false);
  EXPECT_TRUE(q.PopDue(99, 0).empty());
  EXPECT_EQ(q.PopDue(100, 0), std::vector<TimerQueue::Id>{id});
  EXPECT_EQ(*q.NextDeadline(TimerClock::kWall), 200);
  // Late by 3.5 periods: fires once, next deadline is the next period boundary after now.
  EXPECT_EQ(q.PopDue(550, 0).size(), 1u);
  EXPECT_EQ(*q.NextDeadline(TimerClock::kWall), 600);
  EXPECT_FALSE(q.NextDeadline(TimerClock::kComponent).has_value());
}

TEST(TimerQueue, SimulatedTimerFiresOncePerCrossedPeriod) {
  TimerQueue q;
  const auto id = q.Add(kNsPerSecond, kNsPerSecond, TimerClock::kComponent, /*catch_up=*/true);
  // The sim jumped 3.2 s at once: three planning cycles are owed.
  EXPECT_EQ(q.PopDue(0, 3'200'000'000), (std::vector<TimerQueue::Id>{id, id, id}));
  EXPECT_EQ(*q.NextDeadline(TimerClock::kComponent), 4 * kNsPerSecond);
}

TEST(TimerQueue, DueTimersComeInDeadlineOrderAndRemoveWorks) {
  TimerQueue q;
  const auto slow = q.Add(30, 30, TimerClock::kComponent, true);
  const auto fast = q.Add(10, 10, TimerClock::kComponent, true);
  // Equal deadlines (30) run in the order the timers were added.
  EXPECT_EQ(q.PopDue(0, 30), (std::vector<TimerQueue::Id>{fast, fast, slow, fast}));
  q.Remove(fast);
  EXPECT_EQ(q.PopDue(0, 60), std::vector<TimerQueue::Id>{slow});
  q.Remove(slow);
  EXPECT_TRUE(q.empty());
  EXPECT_THROW(q.Add(0, 0, TimerClock::kWall, false), std::invalid_argument);
}

}  // namespace
}  // namespace ralc::common
