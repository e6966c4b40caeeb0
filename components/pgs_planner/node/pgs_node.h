#pragma once

// The pgs_planner process (methods ralc, ralc-nomarg, alcv2): when the explorer enters region refinement
// (region k) or global stabilization, a tour over the convex hull of the keyframe positions — those inside
// region k's rectangle, or the whole graph — from the vertex nearest the robot, clockwise then
// counter-clockwise (core/pgs_planner.h). Each explorer cycle in those phases it proposes the current
// waypoint on exploration/proposals/pgs (waypoints: the rest of the tour); the navigator's outcome for
// the explorer's goal at that waypoint advances the tour (reached, or skipped with the navigator's reason).
// When the tour is over the proposal says done.

#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "components/common/core/config.h"
#include "components/common/runtime/node_context.h"
#include "components/grid/node/map_inputs.h"
#include "components/pgs_planner/core/pgs_planner.h"
#include "components/region_manager/node/region_inputs.h"

namespace ralc::pgs_planner {

struct PgsNodeOptions {
  PgsOptions tour;

  static const common::config::Schema<PgsNodeOptions>& Schema();
};

class PgsNode : public runtime::Node {
 public:
  PgsNode(runtime::NodeContext& ctx, const PgsNodeOptions& options);
  ~PgsNode() override;

 private:
  void OnState(const ralc_msgs::ExplorationState& m);

  runtime::NodeContext& ctx_;
  PgsNodeOptions options_;
  PgsPlanner planner_;
  grid::MapPose pose_;
  std::vector<Point> keyframes_;  // all of the graph's, map frame
  std::map<std::uint32_t, region_manager::RegionView> regions_;
  std::optional<std::pair<int, std::uint32_t>> tour_;  // (phase, region) of the tour in progress
  std::uint64_t goal_id_ = 0;                          // the explorer's goal at the current waypoint
  std::uint64_t newest_id_ = 0;                        // the newest keyframe id seen
  std::uint64_t tour_start_id_ = 0;                    // the newest keyframe id when the tour started
  std::uint32_t last_cycle_ = 0;
  std::uint64_t seq_ = 0, tours_ = 0, reached_ = 0, skipped_ = 0;
  std::unique_ptr<dds::Publisher<ralc_msgs::PlannerProposal>> proposal_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::Odometry>> odom_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::PoseGraph>> graph_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::RegionArray>> regions_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::ExplorationState>> state_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::ExplorationGoal>> goal_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::NavigationStatus>> nav_sub_;
};

}  // namespace ralc::pgs_planner
