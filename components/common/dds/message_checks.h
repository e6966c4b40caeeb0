#pragma once

// What a component accepts from the network (issue #12, "bad DDS data"; docs/topics.md "Validation").
// NodeContext::Subscribe runs CheckMessage on every sample before the component sees it, and CheckStamp
// on stamped ones: a refused sample is counted in the component's heartbeat (rejected_messages,
// last_rejected) and logged, never handed on. A handler that throws is counted the same way.
//
// The rules are the type's own, without context: numbers finite (but for documented sentinels: a depth
// range may be NaN, below the minimum, or +inf, no return; a cost, a utility, a distance or a KLD may be
// infinite), positions within 1,000 km, speeds and rates within physical bounds, sequences and strings
// within sizes no ralc publisher comes near, enums within their IDL values, grids whose cells match
// their size, graphs whose edges name their nodes, region ids set (they start at 1). Ids that are unknown to a
// component (a reply to a request it did not make, a region it has not heard of) are its own check.

#include <string>

#include "components/common/core/clock.h"
#include "components/common/core/topics.h"
#include "idl/ralc_msgs.h"

namespace ralc::dds {

// "" when the sample is acceptable, else the first fault: "field: what".
std::string CheckMessage(const ralc_msgs::DepthScan& m);
std::string CheckMessage(const ralc_msgs::Imu& m);
std::string CheckMessage(const ralc_msgs::WheelTicks& m);
std::string CheckMessage(const ralc_msgs::FeatureFrame& m);
std::string CheckMessage(const ralc_msgs::PoseStamped2D& m);
std::string CheckMessage(const ralc_msgs::TwistStamped2D& m);
std::string CheckMessage(const ralc_msgs::Odometry& m);
std::string CheckMessage(const ralc_msgs::Keyframe& m);
std::string CheckMessage(const ralc_msgs::PoseGraph& m);
std::string CheckMessage(const ralc_msgs::CovarianceRequest& m);
std::string CheckMessage(const ralc_msgs::CovarianceReply& m);
std::string CheckMessage(const ralc_msgs::MarginalizeRequest& m);
std::string CheckMessage(const ralc_msgs::MarginalizeResult& m);
std::string CheckMessage(const ralc_msgs::OccupancyGrid& m);
std::string CheckMessage(const ralc_msgs::Submap& m);
std::string CheckMessage(const ralc_msgs::RegionArray& m);
std::string CheckMessage(const ralc_msgs::PlannerProposal& m);
std::string CheckMessage(const ralc_msgs::ExplorationGoal& m);
std::string CheckMessage(const ralc_msgs::ControlCommand& m);
std::string CheckMessage(const ralc_msgs::ExplorationState& m);
std::string CheckMessage(const ralc_msgs::NavigationStatus& m);
std::string CheckMessage(const ralc_msgs::SnapshotRequest& m);
std::string CheckMessage(const ralc_msgs::SnapshotReply& m);
std::string CheckMessage(const ralc_msgs::CheckpointSave& m);
std::string CheckMessage(const ralc_msgs::CheckpointRecover& m);
std::string CheckMessage(const ralc_msgs::CheckpointEvent& m);
std::string CheckMessage(const ralc_msgs::ComponentStatus& m);
std::string CheckMessage(const ralc_msgs::SimClock& m);
std::string CheckMessage(const ralc_msgs::LockstepAck& m);
std::string CheckMessage(const ralc_msgs::SimTeleport& m);
std::string CheckMessage(const ralc_msgs::SimObstacle& m);
std::string CheckMessage(const ralc_msgs::BenchPayload& m);

// How far a stamp may lie ahead of the receiver's clock, and how old a sample of a sensor or command
// topic (QoS ralc.sensor, ralc.command: data that is only worth acting on while fresh) may be.
inline constexpr common::TimeNs kMaxStampAheadNs = 10'000'000'000;
inline constexpr common::TimeNs kMaxFreshAgeNs = 10'000'000'000;

// Stamps at or past this (1973) are Unix time; below it, sim time (a simulator's clock starts at 0).
inline constexpr common::TimeNs kUnixEpochSinceNs = 100'000'000'000'000'000;

// The stamp against the receiver's clock `now`: negative stamps always; ahead by more than
// kMaxStampAheadNs, or (sensor and command topics) older than kMaxFreshAgeNs, when the two can be
// compared: the clock runs (now > 0: a sim clock before its first tick says nothing) and both are Unix
// time or both sim time (a component on wall time may read sim-stamped data: free-running simulation).
// control/command is stamped by the operator's tools, whose clock may be skewed, and only checked for
// sign.
std::string CheckStamp(const ralc_msgs::Header& h, common::TimeNs now, const common::topics::TopicInfo& topic);

}  // namespace ralc::dds
