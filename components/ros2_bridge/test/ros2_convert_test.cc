// The ROS 2 types: registered under ROS 2's names, serialized in ROS 2's layout (plain CDR, fields in the
// order of ROS 2's message definitions), and filled from ralc's messages as ROS 2 tools read them.
#include "components/ros2_bridge/node/ros2_convert.h"

#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "idl/ros2_type_support.h"

namespace ralc::ros2_bridge {
namespace {

template <class T>
std::vector<std::uint8_t> Serialize(T m) {
  typename ralc_msgs::TypeSupport<T>::PubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  EXPECT_TRUE(type.serialize(&m, &payload));
  return {payload.data, payload.data + payload.length};
}

// A little-endian plain-CDR writer: what ROS 2's rmw_fastrtps puts on the wire for these messages.
struct Cdr {
  std::vector<std::uint8_t> bytes{0x00, 0x01, 0x00, 0x00};  // encapsulation: CDR_LE
  void Align(std::size_t n) {
    while ((bytes.size() - 4) % n != 0) bytes.push_back(0);
  }
  template <class V>
  void Put(V v) {
    Align(sizeof(V));
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    bytes.insert(bytes.end(), p, p + sizeof(V));
  }
  void String(const std::string& s) {
    Put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    bytes.insert(bytes.end(), s.begin(), s.end());
    bytes.push_back(0);
  }
  void Time(std::int32_t sec, std::uint32_t nsec) { Put(sec), Put(nsec); }
  void Pose(double x, double y, double yaw) {
    Put(x), Put(y), Put(0.0);
    Put(0.0), Put(0.0), Put(std::sin(yaw / 2)), Put(std::cos(yaw / 2));
  }
};

TEST(Ros2Types, RegisterUnderRos2sNames) {
  EXPECT_STREQ(ralc_msgs::TypeSupport<nav_msgs::msg::OccupancyGrid>::kName, "nav_msgs::msg::dds_::OccupancyGrid_");
  EXPECT_STREQ(ralc_msgs::TypeSupport<sensor_msgs::msg::LaserScan>::kName, "sensor_msgs::msg::dds_::LaserScan_");
  EXPECT_STREQ(ralc_msgs::TypeSupport<tf2_msgs::msg::TFMessage>::kName, "tf2_msgs::msg::dds_::TFMessage_");
  EXPECT_STREQ(ralc_msgs::TypeSupport<nav_msgs::msg::Path>::kName, "nav_msgs::msg::dds_::Path_");
  EXPECT_STREQ(ralc_msgs::TypeSupport<rosgraph_msgs::msg::Clock>::kName, "rosgraph_msgs::msg::dds_::Clock_");
  // The TopicDataType registers the same name (what discovery announces).
  nav_msgs::msg::OccupancyGridPubSubType t;
  EXPECT_STREQ(t.getName(), "nav_msgs::msg::dds_::OccupancyGrid_");
  geometry_msgs::msg::PoseStampedPubSubType p;
  EXPECT_STREQ(p.getName(), "geometry_msgs::msg::dds_::PoseStamped_");
}

TEST(Ros2Types, AMapIsOnTheWireAsRos2sOccupancyGrid) {
  ralc_msgs::OccupancyGrid m;
  m.header().stamp_ns(12'250'000'000);
  m.header().frame_id("map");
  m.resolution_m(0.05f);
  m.width(3);
  m.height(2);
  m.origin().x(-1.5);
  m.origin().y(2.0);
  m.origin().yaw(0.0);
  m.data({-1, 0, 100, 50, 0, -1});
  const nav_msgs::msg::OccupancyGrid r = ToRosMap(m, "map");
  EXPECT_EQ(r.header().stamp().sec(), 12);
  EXPECT_EQ(r.header().stamp().nanosec(), 250'000'000u);
  EXPECT_EQ(r.info().width(), 3u);
  EXPECT_EQ(r.info().origin().orientation().w(), 1.0);
  EXPECT_EQ(r.data(), m.data());

  Cdr c;
  c.Time(12, 250'000'000), c.String("map");                        // header
  c.Time(12, 250'000'000), c.Put(0.05f), c.Put<std::uint32_t>(3);  // info
  c.Put<std::uint32_t>(2), c.Pose(-1.5, 2.0, 0.0);
  c.Put<std::uint32_t>(6);
  for (const auto v : m.data()) c.bytes.push_back(static_cast<std::uint8_t>(v));
  const auto got = Serialize(r);
  std::size_t first = 0;
  while (first < got.size() && first < c.bytes.size() && got[first] == c.bytes[first]) ++first;
  EXPECT_EQ(got, c.bytes) << "sizes " << got.size() << " / " << c.bytes.size() << ", first difference at byte "
                          << first;
}

TEST(Ros2Types, AScanIsOnTheWireAsRos2sLaserScan) {
  ralc_msgs::DepthScan m;
  m.header().stamp_ns(3'000'000'001);
  m.angle_min_rad(-0.75f);
  m.angle_increment_rad(0.5f);
  m.range_min_m(0.2f);
  m.range_max_m(4.0f);
  m.ranges({1.0f, NAN, 2.5f, 3.0f});
  const sensor_msgs::msg::LaserScan r = ToRosScan(m, "depth_camera", 0.1f);
  EXPECT_FLOAT_EQ(r.angle_max(), 0.75f);
  EXPECT_TRUE(std::isnan(r.ranges()[1]));
  Cdr c;
  c.Time(3, 1), c.String("depth_camera");
  for (const float f : {-0.75f, 0.75f, 0.5f, 0.0f, 0.1f, 0.2f, 4.0f}) c.Put(f);
  c.Put<std::uint32_t>(4);
  for (const float f : m.ranges()) c.Put(f);
  c.Put<std::uint32_t>(0);  // intensities
  EXPECT_EQ(Serialize(r), c.bytes);
}

TEST(Ros2Types, TransformsPosesAndTheTrajectory) {
  const auto tf = ToRosTransform(5'000'000'000, "map", "odom", {1.0, -2.0, M_PI / 2});
  EXPECT_EQ(tf.header().frame_id(), "map");
  EXPECT_EQ(tf.child_frame_id(), "odom");
  EXPECT_NEAR(tf.transform().rotation().z(), std::sqrt(0.5), 1e-12);
  tf2_msgs::msg::TFMessage msg;
  msg.transforms().push_back(tf);
  Cdr c;
  c.Put<std::uint32_t>(1);
  c.Time(5, 0), c.String("map"), c.String("odom");
  c.Put(1.0), c.Put(-2.0), c.Put(0.0), c.Put(0.0), c.Put(0.0), c.Put(std::sin(M_PI / 4)), c.Put(std::cos(M_PI / 4));
  EXPECT_EQ(Serialize(msg), c.bytes);

  ralc_msgs::PoseGraph g;
  g.header().stamp_ns(7'000'000'000);
  for (const std::uint64_t id : {3u, 1u, 2u}) {
    ralc_msgs::PoseGraphNode n;
    n.id(id);
    n.T_map_base().x(static_cast<double>(id));
    g.nodes().push_back(n);
  }
  const nav_msgs::msg::Path path = ToRosPath(g, "map");
  ASSERT_EQ(path.poses().size(), 3u);
  EXPECT_EQ(path.poses()[0].pose().position().x(), 1.0) << "oldest keyframe first";
  EXPECT_EQ(path.poses()[2].pose().position().x(), 3.0);
  EXPECT_EQ(path.poses()[1].header().frame_id(), "map");
  EXPECT_EQ(ToRosClock(-500'000'000).clock().sec(), -1);
  EXPECT_EQ(ToRosClock(-500'000'000).clock().nanosec(), 500'000'000u);
}

}  // namespace
}  // namespace ralc::ros2_bridge
