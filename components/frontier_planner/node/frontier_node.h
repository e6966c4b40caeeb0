#pragma once

// The frontier_planner process: mapping/global_map, slam/odometry and slam/pose_graph (the robot's pose
// in the map frame), exploration/state (each new cycle is a request), exploration/goal and
// navigation/status (targets the navigator failed to reach are blacklisted) in; one
// exploration/proposals/frontier message per explorer cycle out. With exploration/regions (R-ALC), only
// frontiers inside the explorer's active region count, and none inside a completed region.

#include <map>
#include <memory>
#include <vector>

#include "components/common/runtime/node_context.h"
#include "components/frontier_planner/core/frontier_planner.h"
#include "components/grid/node/map_inputs.h"
#include "components/region_manager/node/region_inputs.h"

namespace ralc::frontier {

struct FrontierNodeOptions {
  FrontierOptions planner;
  // A target the navigator reached and the planner proposes again this long after (sim time, for the
  // last look to reach the map) is a frontier the sensor cannot resolve: never proposed again.
  double reached_settle_s = 3.0;

  static const common::config::Schema<FrontierNodeOptions>& Schema();
};

class FrontierNode : public runtime::Node {
 public:
  FrontierNode(runtime::NodeContext& ctx, const FrontierNodeOptions& options);
  ~FrontierNode() override;

 private:
  void OnState(const ralc_msgs::ExplorationState& m);

  runtime::NodeContext& ctx_;
  FrontierNodeOptions options_;
  FrontierPlanner planner_;
  std::optional<grid::OccupancyGrid> map_;
  grid::MapPose pose_;
  std::uint32_t last_cycle_ = 0;
  std::map<std::uint64_t, Pose2> goals_;  // frontier goals by id, to blacklist failed ones
  struct Reached {
    Pose2 target;
    common::TimeNs stamp_ns = 0;
  };
  std::vector<Reached> reached_;  // targets reached: proposed again after reached_settle_s, blacklisted
  std::uint64_t seq_ = 0, plans_ = 0, failures_ = 0;
  double scan_ms_total_ = 0, scan_ms_max_ = 0;
  std::string last_reason_;
  std::map<std::uint32_t, Rect> regions_;  // by id, from exploration/regions (R-ALC)
  std::vector<Rect> completed_;
  std::unique_ptr<dds::Publisher<ralc_msgs::PlannerProposal>> proposal_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::OccupancyGrid>> map_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::Odometry>> odom_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::PoseGraph>> graph_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::ExplorationState>> state_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::RegionArray>> regions_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::ExplorationGoal>> goal_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::NavigationStatus>> nav_sub_;
  // A checkpoint restored: what the planner learned about the map since (blacklisted places, the
  // previous target) belongs to the map that was replaced; it starts afresh.
  std::unique_ptr<dds::Subscriber<ralc_msgs::CheckpointEvent>> checkpoint_sub_;
};

}  // namespace ralc::frontier
