#pragma once

// Simulator domain types -> ralc_msgs: the one place they are converted. Frames: depth "depth", IMU "imu",
// wheels "base", features "camera", ground truth "map" (pose T_map_base).

#include "idl/ralc_msgs.h"
#include "sim_bridge/core/simulator.h"

namespace ralc::sim {

ralc_msgs::Header MakeHeader(common::TimeNs stamp, const char* frame, std::uint64_t seq);
ralc_msgs::Pose2D ToMsg(const Pose2& p);
Pose2 FromMsg(const ralc_msgs::Pose2D& p);
ralc_msgs::DepthScan ToMsg(const DepthScanData& d, std::uint64_t seq);
ralc_msgs::Imu ToMsg(const ImuData& d, std::uint64_t seq);
ralc_msgs::WheelTicks ToMsg(const WheelTicksData& d, std::uint64_t seq);
ralc_msgs::FeatureFrame ToMsg(const FeatureFrameData& d, std::uint64_t seq);
ralc_msgs::PoseStamped2D ToMsg(const GroundTruthData& d, std::uint64_t seq);

}  // namespace ralc::sim
