#include "components/ros2_bridge/core/ros2_frames.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace ralc::ros2_bridge {
namespace {

TEST(Ros2Frames, StampsSplitIntoWholeSecondsAndTheNanosecondsPastThem) {
  EXPECT_EQ(SplitStamp(0).sec, 0);
  EXPECT_EQ(SplitStamp(1'500'000'000).sec, 1);
  EXPECT_EQ(SplitStamp(1'500'000'000).nanosec, 500'000'000u);
  // Before the epoch: floor, nanosec never negative (builtin_interfaces/Time).
  EXPECT_EQ(SplitStamp(-1).sec, -1);
  EXPECT_EQ(SplitStamp(-1).nanosec, 999'999'999u);
  EXPECT_EQ(SplitStamp(INT64_MAX).sec, INT32_MAX) << "clamped";
}

TEST(Ros2Frames, YawRoundTripsThroughAUnitQuaternionAboutZ) {
  for (const double yaw : {0.0, 0.3, -1.2, 3.0, -3.1}) {
    const Quaternion q = YawToQuaternion(yaw);
    EXPECT_NEAR(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, 1e-12);
    EXPECT_EQ(q.x, 0.0);
    EXPECT_EQ(q.y, 0.0);
    EXPECT_NEAR(QuaternionToYaw(q), yaw, 1e-12);
  }
  EXPECT_EQ(YawToQuaternion(0).w, 1.0);
}

TEST(Ros2Frames, TopicNamesFollowRmwFastrtpsAndRefuseBadNamespaces) {
  EXPECT_EQ(Ros2TopicName("", "map"), "rt/map");
  EXPECT_EQ(Ros2TopicName("robot1", "map"), "rt/robot1/map");
  EXPECT_EQ(Ros2TopicName("/fleet/robot1/", "tf"), "rt/fleet/robot1/tf");
  EXPECT_THROW(Ros2TopicName("robot-1", "map"), std::invalid_argument);
  EXPECT_THROW(Ros2TopicName("1robot", "map"), std::invalid_argument);
  EXPECT_THROW(Ros2TopicName("a//b", "map"), std::invalid_argument);
}

TEST(Ros2Frames, LaserAngleMaxIsTheLastRaysAngle) {
  EXPECT_FLOAT_EQ(LaserAngleMax(-0.5f, 0.01f, 101), 0.5f);
  EXPECT_FLOAT_EQ(LaserAngleMax(-0.5f, 0.01f, 0), -0.5f);
}

}  // namespace
}  // namespace ralc::ros2_bridge
