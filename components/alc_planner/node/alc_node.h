#pragma once

// The alc_planner process (methods ralc, ralc-nomarg, alcv2): each explorer cycle in discovery, the ALC
// candidates of the pose graph (core/candidates.h) — inside the explorer's region when restrict_to_region,
// over the whole graph otherwise (ALCv2 mode) — their joint covariances with the newest keyframe asked of
// the pose graph (slam/covariance_request, the cycle as the request id), and, on the reply, the target by
// reward with A* travel distances on the global map; one exploration/proposals/alc message per cycle,
// valid when the planner is active (Delta U at the target above du_threshold).
//
// A candidate the robot was sent to (an ALC goal reached or failed) is not proposed again: the closure
// was attempted; if it did not happen, the place does not give one.

#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "components/alc_planner/core/candidates.h"
#include "components/common/runtime/node_context.h"
#include "components/grid/core/costmap.h"
#include "components/grid/node/map_inputs.h"
#include "components/region_manager/node/region_inputs.h"

namespace ralc::alc_planner {

struct AlcNodeOptions {
  CandidateOptions candidates;
  TargetOptions target;
  double closure_sigma_m = 0.05;    // R: the expected noise of a closure (translation, each axis)
  double closure_sigma_rad = 0.03;  // and rotation
  bool restrict_to_region = true;   // R-ALC: only candidates inside the explorer's region (false: ALCv2)
  double tried_radius_m = 1.0;      // a candidate within this of one already tried is skipped
  grid::CostmapOptions costmap;

  static const common::config::Schema<AlcNodeOptions>& Schema();
};

class AlcNode : public runtime::Node {
 public:
  AlcNode(runtime::NodeContext& ctx, const AlcNodeOptions& options);
  ~AlcNode() override;

 private:
  void OnState(const ralc_msgs::ExplorationState& m);
  void OnReply(const ralc_msgs::CovarianceReply& m);
  void Publish(std::uint32_t cycle, std::uint32_t region, const std::optional<Evaluated>& target, bool active,
               const std::string& reason);

  runtime::NodeContext& ctx_;
  AlcNodeOptions options_;
  std::optional<grid::OccupancyGrid> map_;
  grid::Costmap costmap_;      // of map_ at the latest reply, kept for its storage
  grid::Wavefront wavefront_;  // from the robot at the latest reply
  grid::MapPose pose_;
  std::vector<KeyframeInfo> keyframes_;
  std::uint64_t newest_ = 0;
  std::map<std::uint32_t, region_manager::RegionView> regions_;
  struct Pending {
    std::uint32_t cycle = 0, region = 0;
    Pose2 robot;
    std::vector<Candidate> candidates;
  };
  std::optional<Pending> pending_;
  std::uint32_t last_cycle_ = 0;
  std::map<std::uint64_t, Pose2> goals_;  // ALC goals by id
  std::vector<Pose2> tried_;
  std::uint64_t seq_ = 0, req_seq_ = 0, proposals_ = 0, active_ = 0, replies_ = 0;
  std::string last_reason_;
  std::unique_ptr<dds::Publisher<ralc_msgs::PlannerProposal>> proposal_pub_;
  std::unique_ptr<dds::Publisher<ralc_msgs::CovarianceRequest>> request_pub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::CovarianceReply>> reply_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::OccupancyGrid>> map_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::Odometry>> odom_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::PoseGraph>> graph_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::RegionArray>> regions_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::ExplorationState>> state_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::ExplorationGoal>> goal_sub_;
  std::unique_ptr<dds::Subscriber<ralc_msgs::NavigationStatus>> nav_sub_;
};

}  // namespace ralc::alc_planner
