// ralc_ros2_bridge as a process: ralc's messages come out as ROS 2 standard messages on ROS 2's topic
// names with ROS 2's registered type names (what RViz2 and Nav2 match on), read here by subscribers of
// the ROS 2 types themselves, and listed by `ralc topic list` from discovery. On this test's own domain.

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "components/common/core/topics.h"
#include "components/common/dds/participant.h"
#include "components/common/dds/pubsub.h"
#include "components/launch/core/process.h"
#include "idl/ros2_type_support.h"
#include "tests/support/harness.h"

namespace ralc {
namespace {

using namespace std::chrono_literals;
using ralc::testing::Bin;
using ralc::testing::OutputWatcher;
namespace topics = common::topics;

// The newest message of one ROS 2 topic.
template <class T>
struct Latest {
  Latest(dds::Participant& p, const topics::TopicInfo& t)
      : sub(p, t, [this](const T& m) {
          std::lock_guard<std::mutex> lock(mutex);
          last = m;
          ++count;
        }) {}
  std::optional<T> Get() {
    std::lock_guard<std::mutex> lock(mutex);
    return last;
  }
  std::mutex mutex;
  std::optional<T> last;
  int count = 0;
  dds::Subscriber<T> sub;
};

TEST(Ros2Bridge, RalcMessagesComeOutAsRos2StandardMessagesOnRos2Names) {
  const int domain = ralc::testing::TestDomain(0);
  const std::string d = std::to_string(domain);
  const auto shm_before = ralc::testing::ShmFiles();
  {
    launch::ChildProcess bridge({Bin("ralc_ros2_bridge"), {"--domain", d, "--max-runtime", "60"}, {}});
    launch::ChildProcess named({Bin("ralc_ros2_bridge"),
                                {"--domain", d, "--name", "ros2_bridge_r1", "--set", "namespace=robot1", "--set",
                                 "clock=false", "--max-runtime", "60"},
                                {}});
    OutputWatcher out(bridge), named_out(named);
    ASSERT_FALSE(out.WaitFor("active \\(domain", 20s).empty()) << out.Text();
    ASSERT_FALSE(named_out.WaitFor("active \\(domain", 20s).empty()) << named_out.Text();

    dds::Participant p(dds::ParticipantOptions{"test", domain, dds::ResolveProfileFile("")});
    Latest<nav_msgs::msg::OccupancyGrid> map(p, topics::kRos2Map);
    Latest<sensor_msgs::msg::LaserScan> scan(p, topics::kRos2Scan);
    Latest<tf2_msgs::msg::TFMessage> tf(p, topics::kRos2Tf), tf_static(p, topics::kRos2TfStatic);
    Latest<geometry_msgs::msg::PoseStamped> pose(p, topics::kRos2RobotPose), goal(p, topics::kRos2Goal);
    Latest<nav_msgs::msg::Path> path(p, topics::kRos2Trajectory);
    Latest<rosgraph_msgs::msg::Clock> clock(p, topics::kRos2Clock);
    dds::Publisher<ralc_msgs::OccupancyGrid> map_pub(p, topics::kGlobalMap);
    dds::Publisher<ralc_msgs::DepthScan> scan_pub(p, topics::kDepth);
    dds::Publisher<ralc_msgs::Odometry> odom_pub(p, topics::kOdometry);
    dds::Publisher<ralc_msgs::PoseGraph> graph_pub(p, topics::kPoseGraph);
    dds::Publisher<ralc_msgs::ExplorationGoal> goal_pub(p, topics::kGoal);
    dds::Publisher<ralc_msgs::SimClock> clock_pub(p, topics::kSimClock);
    ASSERT_TRUE(map_pub.WaitForMatched(2, 10s)) << "both bridges subscribe to the map";
    ASSERT_TRUE(map.sub.WaitForMatched(1, 10s)) << "rt/map (the namespaced bridge publishes rt/robot1/map)";

    ralc_msgs::OccupancyGrid m;
    m.header().stamp_ns(42'500'000'000);
    m.resolution_m(0.05f);
    m.width(4);
    m.height(2);
    m.origin().x(-1.0);
    m.origin().y(-0.5);
    m.data({-1, 0, 0, 100, 100, 0, -1, 50});
    ralc_msgs::DepthScan s;
    s.header().stamp_ns(42'500'000'000);
    s.angle_min_rad(-0.5f);
    s.angle_increment_rad(0.25f);
    s.range_min_m(0.2f);
    s.range_max_m(4.0f);
    s.ranges({1.0f, 1.5f, 2.0f, 2.5f, 3.0f});
    ralc_msgs::Odometry o;
    o.header().frame_id("odom");
    o.pose().pose().x(2.0);
    o.pose().pose().y(1.0);
    o.pose().pose().yaw(M_PI / 2);
    ralc_msgs::PoseGraph g;
    g.header().stamp_ns(42'000'000'000);
    g.T_map_odom().x(10.0);
    g.T_map_odom().yaw(M_PI / 2);  // map -> odom: 10 m along x, a quarter turn
    for (const std::uint64_t id : {1u, 2u}) {
      ralc_msgs::PoseGraphNode n;
      n.id(id);
      n.T_map_base().x(10.0 + static_cast<double>(id));
      g.nodes().push_back(n);
    }
    ralc_msgs::ExplorationGoal e;
    e.goal_id(7);
    e.target().x(3.0);
    e.target().y(-4.0);
    ralc_msgs::SimClock c;
    c.sim_time_ns(42'750'000'000);

    // Published until every ROS 2 topic has delivered (reliable, but the bridge may still be matching).
    const auto deadline = std::chrono::steady_clock::now() + 20s;
    std::int64_t t = 42'000'000'000;
    while (std::chrono::steady_clock::now() < deadline) {
      graph_pub.Write(g);
      map_pub.Write(m);
      scan_pub.Write(s);
      t += 100'000'000;  // beyond the 20 Hz rate limit of odom -> base_link
      o.header().stamp_ns(t);
      odom_pub.Write(o);
      goal_pub.Write(e);
      clock_pub.Write(c);
      std::this_thread::sleep_for(200ms);
      // The robot pose counts once it is in the map frame of the graph (before the graph arrives the
      // bridge composes the odometry with the identity, as vio's consumers do).
      const auto rp = pose.Get();
      const bool composed = rp && std::abs(rp->pose().position().x() - 9.0) < 1e-6;
      if (map.Get() && scan.Get() && tf_static.Get() && composed && path.Get() && goal.Get() && clock.Get()) break;
    }
    const auto rm = map.Get();
    ASSERT_TRUE(rm.has_value()) << out.Text();
    EXPECT_EQ(rm->header().frame_id(), "map");
    EXPECT_EQ(rm->header().stamp().sec(), 42);
    EXPECT_EQ(rm->header().stamp().nanosec(), 500'000'000u);
    EXPECT_FLOAT_EQ(rm->info().resolution(), 0.05f);
    EXPECT_EQ(rm->info().width(), 4u);
    EXPECT_EQ(rm->info().origin().position().x(), -1.0);
    EXPECT_EQ(rm->data(), m.data());

    const auto rs = scan.Get();
    ASSERT_TRUE(rs.has_value());
    EXPECT_EQ(rs->header().frame_id(), "depth_camera");
    EXPECT_FLOAT_EQ(rs->angle_max(), 0.5f);
    EXPECT_EQ(rs->ranges(), s.ranges());

    const auto st = tf_static.Get();
    ASSERT_TRUE(st.has_value()) << "rt/tf_static is latched: delivered to a late subscriber";
    ASSERT_EQ(st->transforms().size(), 1u);
    EXPECT_EQ(st->transforms()[0].header().frame_id(), "base_link");
    EXPECT_EQ(st->transforms()[0].child_frame_id(), "depth_camera");
    EXPECT_DOUBLE_EQ(st->transforms()[0].transform().translation().x(), 0.12);

    // The robot in the map: T_map_odom * T_odom_base = (10, 0, pi/2) * (2, 1, pi/2) = (9, 2, pi).
    const auto rp = pose.Get();
    ASSERT_TRUE(rp.has_value());
    EXPECT_EQ(rp->header().frame_id(), "map");
    EXPECT_NEAR(rp->pose().position().x(), 9.0, 1e-9);
    EXPECT_NEAR(rp->pose().position().y(), 2.0, 1e-9);
    EXPECT_NEAR(std::abs(rp->pose().orientation().z()), 1.0, 1e-9);

    const auto rt = tf.Get();
    ASSERT_TRUE(rt.has_value());
    ASSERT_EQ(rt->transforms().size(), 1u);
    const std::string parent = rt->transforms()[0].header().frame_id();
    EXPECT_TRUE(parent == "map" || parent == "odom") << parent;

    const auto rpath = path.Get();
    ASSERT_TRUE(rpath.has_value());
    ASSERT_EQ(rpath->poses().size(), 2u);
    EXPECT_EQ(rpath->poses()[1].pose().position().x(), 12.0);
    EXPECT_EQ(goal.Get()->pose().position().y(), -4.0);
    EXPECT_EQ(clock.Get()->clock().sec(), 42);
    EXPECT_EQ(clock.Get()->clock().nanosec(), 750'000'000u);

    // What ROS 2 tools match on: these names with these registered types, from discovery alone.
    // (Discovery of the bridges' endpoints can take seconds on a loaded machine: asked again, up to 3 times.)
    launch::RunResult list;
    for (int attempt = 0; attempt < 3; ++attempt) {
      list = ralc::testing::Run(Bin("ralc"), {"topic", "list", "-v", "--wait", "3", "--domain", d}, 30);
      if (list.output.find("rt/robot1/map [nav_msgs::msg::dds_::OccupancyGrid_] 1 publisher(s)") != std::string::npos &&
          list.output.find("rt/map [nav_msgs::msg::dds_::OccupancyGrid_] 1 publisher(s)") != std::string::npos)
        break;
    }
    EXPECT_EQ(list.status.code, 0) << list.output;
    for (const auto& r : topics::kRos2Topics) {
      const std::string row = std::string(r.name) + " [" + std::string(r.type) + "] 1 publisher(s)";
      EXPECT_NE(list.output.find(row), std::string::npos) << row << "\n" << list.output;
    }
    EXPECT_NE(list.output.find("rt/robot1/map [nav_msgs::msg::dds_::OccupancyGrid_] 1 publisher(s)"), std::string::npos)
        << list.output;
    EXPECT_NE(list.output.find("rt/robot1/tf [tf2_msgs::msg::dds_::TFMessage_] 1 publisher(s)"), std::string::npos)
        << list.output;
    EXPECT_EQ(list.output.find("rt/robot1/clock"), std::string::npos) << "clock=false" << list.output;

    bridge.Signal(SIGTERM);
    named.Signal(SIGTERM);
    const auto bs = bridge.Wait(20), ns = named.Wait(20);
    ASSERT_TRUE(bs && ns) << "the bridges stop on SIGTERM";
    EXPECT_EQ(bs->code, 0) << out.Text();
    EXPECT_EQ(ns->code, 0) << named_out.Text();
    EXPECT_FALSE(out.WaitFor("maps, .* scans", 5s).empty()) << out.Text();
  }
  EXPECT_EQ(ralc::testing::ShmLeftovers(shm_before, domain), std::vector<std::string>{});
}

}  // namespace
}  // namespace ralc
