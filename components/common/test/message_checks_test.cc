#include "components/common/dds/message_checks.h"

#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>

#include <atomic>
#include <chrono>
#include <limits>
#include <thread>

#include "components/common/runtime/node_context.h"
#include "tests/support/harness.h"

namespace ralc::dds {
namespace {

using namespace std::chrono_literals;
namespace topics = common::topics;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

ralc_msgs::DepthScan Scan() {
  ralc_msgs::DepthScan m;
  m.header().stamp_ns(1000);
  m.angle_min_rad(-0.5f);
  m.angle_increment_rad(0.01f);
  m.range_min_m(0.1f);
  m.range_max_m(5.0f);
  m.ranges({1.0f, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(), 4.9f});
  return m;
}

TEST(MessageChecks, DepthScansKeepTheirSentinelsAndRefuseGarbage) {
  EXPECT_EQ(CheckMessage(Scan()), "") << "NaN (below the minimum) and +inf (no return) are ranges";
  auto m = Scan();
  m.ranges()[0] = -1.0f;
  EXPECT_NE(CheckMessage(m).find("ranges: -1 outside"), std::string::npos) << CheckMessage(m);
  m = Scan();
  m.ranges()[3] = -std::numeric_limits<float>::infinity();
  EXPECT_NE(CheckMessage(m), "");
  m = Scan();
  m.angle_increment_rad(std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(CheckMessage(m), "ranges: NaN");
  m = Scan();
  m.ranges().assign(200'000, 1.0f);
  EXPECT_NE(CheckMessage(m).find("200000 elements"), std::string::npos);
}

TEST(MessageChecks, GridsMustMatchTheirSizeAndCellValues) {
  ralc_msgs::OccupancyGrid g;
  g.resolution_m(0.05f);
  g.width(3);
  g.height(2);
  g.data({-1, 0, 100, 50, 0, 0});
  EXPECT_EQ(CheckMessage(g), "");
  g.data().pop_back();
  EXPECT_NE(CheckMessage(g).find("5 cells of data for 3x2"), std::string::npos) << CheckMessage(g);
  g.data().push_back(101);
  EXPECT_NE(CheckMessage(g).find("a cell of 101"), std::string::npos);
  g.data().back() = 0;
  g.width(100'000);
  g.height(100'000);
  EXPECT_NE(CheckMessage(g).find("cells"), std::string::npos);
  g.width(3);
  g.height(2);
  g.resolution_m(0.0f);
  EXPECT_NE(CheckMessage(g).find("is not > 0"), std::string::npos);
  g.resolution_m(0.05f);
  g.origin().x(kInf);
  EXPECT_EQ(CheckMessage(g), "grid: infinite");
}

TEST(MessageChecks, PoseGraphEdgesMustNameTheirNodes) {
  ralc_msgs::PoseGraph g;
  for (std::uint64_t id : {1, 2}) {
    ralc_msgs::PoseGraphNode n;
    n.id(id);
    g.nodes().push_back(n);
  }
  ralc_msgs::PoseGraphEdge e;
  e.from_id(1);
  e.to_id(2);
  g.edges().push_back(e);
  EXPECT_EQ(CheckMessage(g), "");
  g.edges()[0].to_id(7);
  EXPECT_NE(CheckMessage(g).find("1 -> 7 names a node not in the graph"), std::string::npos);
  g.edges()[0].to_id(2);
  g.edges()[0].kind(static_cast<ralc_msgs::EdgeKind>(9));
  EXPECT_EQ(CheckMessage(g), "edges.kind: unknown value 9");
  g.edges()[0].kind(ralc_msgs::EDGE_ODOMETRY);
  g.nodes()[1].id(1);
  EXPECT_EQ(CheckMessage(g), "nodes.id: 1 twice");
  g.nodes()[1].id(2);
  g.nodes()[1].covariance()[4] = kNan;
  EXPECT_EQ(CheckMessage(g), "nodes.covariance: NaN");
}

TEST(MessageChecks, CommandsAreBounded) {
  ralc_msgs::TwistStamped2D t;
  t.twist().vx(0.3);
  EXPECT_EQ(CheckMessage(t), "");
  t.twist().wz(1e9);
  EXPECT_NE(CheckMessage(t).find("twist: 1e+09 outside"), std::string::npos) << CheckMessage(t);
  ralc_msgs::ExplorationGoal g;
  g.goal_id(3);
  g.target().x(1.0);
  EXPECT_EQ(CheckMessage(g), "");
  g.target().y(2e6);
  EXPECT_NE(CheckMessage(g).find("target: 2e+06 outside"), std::string::npos);
  g.cancel(true);
  EXPECT_EQ(CheckMessage(g), "") << "a cancel carries no target";
  ralc_msgs::ControlCommand c;
  c.command_id(1);
  c.kind(static_cast<ralc_msgs::ControlKind>(42));
  EXPECT_EQ(CheckMessage(c), "kind: unknown value 42");
}

TEST(MessageChecks, RegionsAndTheActiveOneMustBeConsistent) {
  ralc_msgs::RegionArray a;
  ralc_msgs::Region r;
  r.id(1);
  r.bounds().max_x(4);
  r.bounds().max_y(3);
  r.reach(r.bounds());
  a.regions().push_back(r);
  a.active_region_id(1);
  EXPECT_EQ(CheckMessage(a), "");
  a.active_region_id(2);
  EXPECT_EQ(CheckMessage(a), "active_region_id: 2 is not among the regions");
  a.active_region_id(1);
  a.regions()[0].id(0);
  EXPECT_EQ(CheckMessage(a), "regions.id: 0 (ids start at 1)");
  a.regions()[0].id(1);
  a.regions()[0].bounds().min_x(9);
  EXPECT_EQ(CheckMessage(a), "regions.bounds: min above max");
}

TEST(MessageChecks, StampsAgainstTheReceiversClock) {
  ralc_msgs::Header h;
  const common::TimeNs now = common::SecondsToNs(100);
  h.stamp_ns(now);
  EXPECT_EQ(CheckStamp(h, now, topics::kDepth), "");
  h.stamp_ns(-1);
  EXPECT_EQ(CheckStamp(h, now, topics::kDepth), "header.stamp_ns: negative");
  h.stamp_ns(now + common::SecondsToNs(11));
  EXPECT_NE(CheckStamp(h, now, topics::kGlobalMap).find("ahead"), std::string::npos);
  h.stamp_ns(now - common::SecondsToNs(11));
  EXPECT_NE(CheckStamp(h, now, topics::kDepth).find("stale, 11000 ms old"), std::string::npos);
  EXPECT_NE(CheckStamp(h, now, topics::kCmdVel).find("stale"), std::string::npos);
  EXPECT_EQ(CheckStamp(h, now, topics::kGlobalMap), "") << "a latched map may be old";
  EXPECT_EQ(CheckStamp(h, 0, topics::kDepth), "") << "a clock that has not started says nothing";
  h.stamp_ns(common::SecondsToNs(1.8e9));  // wall time, as ralc ctl stamps it
  EXPECT_EQ(CheckStamp(h, now, topics::kControlCommand), "");
  // Time bases: a wall-clock component reading sim-stamped data (free running) compares nothing; two
  // wall clocks do.
  const common::TimeNs wall = common::SecondsToNs(1.8e9);
  h.stamp_ns(common::SecondsToNs(5));
  EXPECT_EQ(CheckStamp(h, wall, topics::kDepth), "");
  h.stamp_ns(wall - common::SecondsToNs(30));
  EXPECT_NE(CheckStamp(h, wall, topics::kDepth).find("stale"), std::string::npos);
  h.stamp_ns(wall + common::SecondsToNs(30));
  EXPECT_EQ(CheckStamp(h, now, topics::kDepth), "") << "a Unix stamp and a sim clock are not compared";
}

// Through NodeContext::Subscribe: a bad sample is counted and not delivered; a handler that throws is
// counted and the component goes on.
TEST(NodeContextChecks, BadSamplesAreCountedNotDeliveredAndAThrowingHandlerIsSurvived) {
  const std::string profile = ResolveProfileFile("");
  Participant sub_participant(ParticipantOptions{"checks_sub", ralc::testing::TestDomain(), profile});
  Participant pub_participant(ParticipantOptions{"checks_pub", ralc::testing::TestDomain(), profile});
  common::ManualClock clock(common::SecondsToNs(10));
  auto strand = std::make_shared<Strand>();
  runtime::TimerService timers(clock, strand);
  common::HealthReport health;
  auto logger = std::make_shared<spdlog::logger>("checks", std::make_shared<spdlog::sinks::null_sink_mt>());
  runtime::NodeContext ctx("checks", sub_participant, clock, strand, timers, health, logger,
                           [](int, const std::string&) {});
  std::atomic<int> delivered{0};
  auto sub = ctx.Subscribe<ralc_msgs::DepthScan>(topics::kDepth, [&](const ralc_msgs::DepthScan& m) {
    ++delivered;
    if (m.ranges().size() == 1) throw std::runtime_error("one ray is not a scan");
  });
  Publisher<ralc_msgs::DepthScan> pub(pub_participant, topics::kDepth);
  ASSERT_TRUE(pub.WaitForMatched(1, 10s));
  auto good = Scan();
  good.header().stamp_ns(clock.Now());
  auto nan = good;
  nan.range_max_m(std::numeric_limits<float>::quiet_NaN());
  auto stale = good;
  stale.header().stamp_ns(clock.Now() - common::SecondsToNs(60));
  auto thrower = good;
  thrower.ranges({1.0f});
  for (const auto* m : {&good, &nan, &stale, &thrower, &good}) pub.Write(*m);
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (health.rejections().count < 3 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(10ms);
  while (delivered.load() < 3 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(10ms);
  EXPECT_EQ(delivered.load(), 3) << "two good scans and the one that throws";
  const auto r = health.rejections();
  EXPECT_EQ(r.count, 3u);
  EXPECT_EQ(r.last, "sensors/depth: the handler failed: one ray is not a scan");
  timers.Stop();
}

}  // namespace
}  // namespace ralc::dds
